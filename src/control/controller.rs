//! The robust passivity-based controller (MATH §4; ARMOUR §VII):
//!
//! `q̇_a = q̇_d + K_r e`, `q̈_a = q̈_d + K_r ė`, `r = ė + K_r e`,
//! `τ_nom = RNEA(q, q̇, q̇_a, q̈_a; Δ₀)`, `ρ_j ≥ max_Δ |τ_j(…; Δ) − τ_nom,j|`
//! (interval RNEA over the parameter box), `V̂ = ½ σ_M ‖r‖² ≥ V(r)`,
//! `h = V_M − V̂`, `λ = max(0, −α h/‖r‖ + ‖ρ‖)`, `u = τ_nom + λ r/‖r‖`.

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
}

/// The controller for one model: nominal and interval parameters, gains and
/// the tracking bounds (which carry the certified `σ_m`, `σ_M`).
pub struct RobustController<'a> {
    pub model: &'a Model,
    pub bounds: TrackingBounds,
    nominal: Vec<BodyParams<Float>>,
    interval: Vec<BodyParams<Intervals>>,
}

impl<'a> RobustController<'a> {
    pub fn new(model: &'a Model, bounds: TrackingBounds) -> Self {
        RobustController { model, bounds, nominal: model.nominal_params(&Float), interval: model.interval_params(&Intervals) }
    }

    /// The input at state `(q, q̇)` tracking `(q_d, q̇_d, q̈_d)`.
    pub fn control(&self, q: &[f64], qd: &[f64], q_des: &[f64], qd_des: &[f64], qdd_des: &[f64]) -> ControlOutput {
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
        let tau_box = rnea(&Intervals, self.model, &self.interval, &RneaInput { q: &iq, qd: &iqd, qd_aux: Some(&iqa), qdd: &iqdd, gravity: true }).tau;
        let rho: Vec<f64> = (0..n)
            .map(|j| {
                let t = Interval::point(tau_nom[j]);
                (tau_box[j] - t).mag()
            })
            .collect();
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
        ControlOutput { u, tau_nom, rho, rho_norm, lambda, r }
    }
}
