//! The robust passivity-based controller (MATH §4; ARMOUR §VII):
//!
//! `q̇_a = q̇_d + K_r e`, `q̈_a = q̈_d + K_r ė`, `r = ė + K_r e`,
//! `τ_nom = RNEA(q, q̇, q̇_a, q̈_a; Δ₀)`, `ρ_j ≥ max_Δ |τ_j(…; Δ) − τ_nom,j|`
//! ([`MismatchBound`]), `V̂ = ½ σ_M ‖r‖² ≥ V(r)`,
//! `h = V_M − V̂`, `λ = max(0, −α h/‖r‖ + ‖ρ‖)`, `u = τ_nom + λ r/‖r‖`.

use super::mismatch::{MismatchBound, ROUNDING_ALLOWANCE};
use super::tracking::TrackingBounds;
use crate::dynamics::{rnea, RneaInput};
use crate::interval::round::{add_up, mul_up, sqrt_up};
use crate::interval::Interval;
use crate::model::{BodyParams, Model};
use crate::spatial::{Float, Intervals};

/// One evaluation of the control law.
#[derive(Clone, Debug)]
pub struct ControlOutput {
    /// Applied input.
    pub u: Vec<f64>,
    pub tau_nom: Vec<f64>,
    /// Per-joint disturbance bound `ρ_j`.
    pub rho: Vec<f64>,
    /// Upper bound of `‖ρ‖`.
    pub rho_norm: f64,
    pub lambda: f64,
    /// `r = ė + K_r e`.
    pub r: Vec<f64>,
    /// Whether the float `τ_nom` was within [`ROUNDING_ALLOWANCE`] of its
    /// rigorous enclosure (the premise of `ρ`); `false` voids the guarantee.
    pub rounding_ok: bool,
}

/// The controller for one model: nominal and interval parameters, gains and
/// the tracking bounds (which carry the certified `σ_m`, `σ_M`).
pub struct RobustController<'a> {
    pub model: &'a Model,
    pub bounds: TrackingBounds,
    nominal: Vec<BodyParams<Float>>,
    nominal_iv: Vec<BodyParams<Intervals>>,
    mismatch: MismatchBound,
}

impl<'a> RobustController<'a> {
    pub fn new(model: &'a Model, bounds: TrackingBounds) -> Self {
        RobustController { model, bounds, nominal: model.nominal_params(&Float), nominal_iv: model.nominal_params(&Intervals), mismatch: MismatchBound::new(model) }
    }

    /// The input at state `(q, q̇)` tracking `(q_d, q̇_d, q̈_d)`, with the
    /// run-time check of the rounding allowance.
    pub fn control(&self, q: &[f64], qd: &[f64], q_des: &[f64], qd_des: &[f64], qdd_des: &[f64]) -> ControlOutput {
        self.control_with(q, qd, q_des, qd_des, qdd_des, true)
    }

    /// As [`RobustController::control`]; `check_rounding = false` skips the
    /// rounding check (`rounding_ok` is then `true`), e.g. at the inner
    /// stages of an integrator whose steps are checked.
    pub fn control_with(&self, q: &[f64], qd: &[f64], q_des: &[f64], qd_des: &[f64], qdd_des: &[f64], check_rounding: bool) -> ControlOutput {
        let n = self.model.dof();
        let kr = self.bounds.gains.k_r;
        let e: Vec<f64> = (0..n).map(|j| q_des[j] - q[j]).collect();
        let ed: Vec<f64> = (0..n).map(|j| qd_des[j] - qd[j]).collect();
        let qd_a: Vec<f64> = (0..n).map(|j| qd_des[j] + kr * e[j]).collect();
        let qdd_a: Vec<f64> = (0..n).map(|j| qdd_des[j] + kr * ed[j]).collect();
        let r: Vec<f64> = (0..n).map(|j| ed[j] + kr * e[j]).collect();
        let input = RneaInput { q, qd, qd_aux: Some(&qd_a), qdd: &qdd_a, gravity: true };
        let tau_nom = rnea(&Float, self.model, &self.nominal, &input).tau;
        let pt = |v: &[f64]| -> Vec<Interval> { v.iter().map(|&x| Interval::point(x)).collect() };
        let (iq, iqd, iqa, iqdd) = (pt(q), pt(qd), pt(&qd_a), pt(&qdd_a));
        // ρ and, for the rounding check, the exact nominal torque's interval
        // RNEA: the same state, so one forward kinematics serves both.
        let (rho, exact_nom) = self.mismatch.rho_and_also(&iq, &iqd, &iqa, &iqdd, check_rounding.then_some((self.model, self.nominal_iv.as_slice())));
        let rounding_ok = exact_nom.is_none_or(|exact_nom| (0..n).all(|j| (exact_nom[j] - Interval::point(tau_nom[j])).mag() <= ROUNDING_ALLOWANCE));
        let rho_norm = sqrt_up(rho.iter().fold(0.0, |acc, &x| add_up(acc, mul_up(x, x))));
        let r_norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        let g = self.bounds.gains;
        let mut u = tau_nom.clone();
        let mut lambda = 0.0;
        if r_norm > 0.0 {
            let v_hat = 0.5 * self.bounds.sigma_max * r_norm * r_norm;
            let h = g.v_m - v_hat;
            lambda = (-g.alpha * h / r_norm + rho_norm).max(0.0);
            for j in 0..n {
                u[j] += lambda * r[j] / r_norm;
            }
        }
        ControlOutput { u, tau_nom, rho, rho_norm, lambda, r, rounding_ok }
    }
}
