//! The robust passivity-based controller (MATH §4; ARMOUR §VII):
//!
//! `q̇_a = q̇_d + K_r e`, `q̈_a = q̈_d + K_r ė`, `r = ė + K_r e`,
//! `τ_nom = RNEA(q, q̇, q̇_a, q̈_a; Δ₀)`, `ρ_j ≥ max_Δ |τ_j(…; Δ) − τ_nom,j|`
//! ([`MismatchBound`]), `V̂ = ½ σ_M ‖r‖² ≥ V(r)`,
//! `h = V_M − V̂`, `λ = max(0, −α h/‖r‖ + ‖ρ‖)`, `u = τ_nom + λ r/‖r‖`.
//!
//! The law runs in floats. A checked call also proves, in interval
//! arithmetic at the exact error signals, what the tracking guarantee needs
//! of that float evaluation: `τ_nom` within its rounding allowance, the
//! Lyapunov decrease condition, and the robust input within its bound
//! (premises (H5)–(H7), `proofs/control_tracking.md`). The exact signals are
//! those of the exact plan, given as enclosures ([`RobustController::control_against`]),
//! or the float arguments themselves ([`RobustController::control`]).

use super::mismatch::{MismatchBound, ROUNDING_ALLOWANCE};
use super::tracking::TrackingBounds;
use crate::dynamics::{rnea, RneaInput};
use crate::interval::round::{add_up, mul_up, sqrt_up};
use crate::interval::Interval;
use crate::model::{BodyParams, Model};
use crate::spatial::{Float, Intervals};
use crate::trajectory::PlanEnclosure;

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
    /// Whether the applied input met the Lyapunov decrease condition at
    /// the exact error signals ([`RobustController::decrease_condition_holds`]
    /// at [`TrackingBounds::checked_level`]) and the applied robust input
    /// `u − τ_nom` stayed within `robust_input_bound(rho_norm)` in 2-norm;
    /// `false` voids the guarantee.
    pub decrease_ok: bool,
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
    /// checks (`rounding_ok` and `decrease_ok` are then `true`), e.g. at the
    /// inner stages of an integrator whose steps are checked. A checked call
    /// takes the float desired signals as the exact ones; where they are the
    /// float evaluation of a plan, use [`RobustController::control_against`].
    pub fn control_with(&self, q: &[f64], qd: &[f64], q_des: &[f64], qd_des: &[f64], qdd_des: &[f64], check_rounding: bool) -> ControlOutput {
        self.control_impl(q, qd, q_des, qd_des, qdd_des, &PlanEnclosure::points(q_des, qd_des, qdd_des), check_rounding)
    }

    /// A checked call whose law is evaluated at the float desired signals
    /// `q_des`, `qd_des`, `qdd_des` and whose premises (H5)–(H7) are proved
    /// for the exact desired signals `exact` encloses (the exact chain of
    /// plans the reachable sets enclose, `proofs/control_tracking.md`): `ρ`
    /// and the rounding check over the `q̇_a`, `q̈_a` of every signal in
    /// `exact`, the decrease condition over every such `r`.
    pub fn control_against(&self, q: &[f64], qd: &[f64], q_des: &[f64], qd_des: &[f64], qdd_des: &[f64], exact: &PlanEnclosure) -> ControlOutput {
        self.control_impl(q, qd, q_des, qd_des, qdd_des, exact, true)
    }

    /// The law at the float desired signals; `ρ` over the exact ones in
    /// `desired`, and with `check`, the premises (H5)–(H7) for them.
    #[allow(clippy::too_many_arguments)]
    fn control_impl(&self, q: &[f64], qd: &[f64], q_des: &[f64], qd_des: &[f64], qdd_des: &[f64], desired: &PlanEnclosure, check_rounding: bool) -> ControlOutput {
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
        // ρ is taken at enclosures of the exact q̇_a, q̈_a (of the exact
        // desired signals on a checked call, of these floats otherwise), so
        // it bounds the mismatch the error equation has, not the one at
        // their rounded values.
        let exact_aux = |des: &[Interval], rate_des: &[Interval], rate: &[f64]| -> Vec<Interval> { (0..n).map(|j| rate_des[j] + Interval::point(kr) * (des[j] - Interval::point(rate[j]))).collect() };
        let (iqa, iqdd) = (exact_aux(&desired.q, &desired.qd, q), exact_aux(&desired.qd, &desired.qdd, qd));
        let (iq, iqd) = (pt(q), pt(qd));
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
        let decrease_ok = !check_rounding || (self.decrease_condition_holds(q, qd, desired, rho_norm, &u, &tau_nom, self.bounds.checked_level()) && self.robust_input_within(&u, &tau_nom, rho_norm));
        ControlOutput { u, tau_nom, rho, rho_norm, lambda, r, rounding_ok, decrease_ok }
    }

    /// The run-time check (H6) of `proofs/control_tracking.md`: for every
    /// `r = ė + K_r e` with `e = q_d − q` and the desired `q_d`, `q̇_d` in
    /// `desired` (`exact`'s enclosures; `qdd` is not used),
    /// `‖r‖ ρ̄ − rᵀ v ≤ α (level − ½ σ_M ‖r‖²)`, where `v = u − τ_nom` is the
    /// applied robust input, exactly. With `ρ̄ ≥ ‖w‖` it gives
    /// `V̇ ≤ α (level − V)` whatever rounding the law's evaluation made.
    #[allow(clippy::too_many_arguments)]
    pub fn decrease_condition_holds(&self, q: &[f64], qd: &[f64], desired: &PlanEnclosure, rho_norm: f64, u: &[f64], tau_nom: &[f64], level: f64) -> bool {
        let p = Interval::point;
        let (g, n) = (self.bounds.gains, self.model.dof());
        let r: Vec<Interval> = (0..n).map(|j| (desired.qd[j] - p(qd[j])) + p(g.k_r) * (desired.q[j] - p(q[j]))).collect();
        let norm2 = r.iter().fold(Interval::ZERO, |acc, x| acc + x.sqr());
        let Ok(norm) = norm2.sqrt() else { return false };
        let dot = (0..n).fold(Interval::ZERO, |acc, j| acc + r[j] * (p(u[j]) - p(tau_nom[j])));
        let slack = p(g.alpha) * (p(level) - p(0.5 * self.bounds.sigma_max) * norm2);
        (norm * p(rho_norm) - dot - slack).hi() <= 0.0
    }

    /// The run-time check (H7) of `proofs/control_input_bound.md`: the
    /// applied robust input `v = u − τ_nom`, exactly, has
    /// `‖v‖₂ ≤ robust_input_bound(ρ̄)`, the bound the reachable sets' input
    /// and acceleration enclosures use.
    pub fn robust_input_within(&self, u: &[f64], tau_nom: &[f64], rho_norm: f64) -> bool {
        let norm2 = u.iter().zip(tau_nom).fold(Interval::ZERO, |acc, (&a, &b)| acc + (Interval::point(a) - Interval::point(b)).sqr());
        sqrt_up(norm2.hi()) <= self.bounds.robust_input_bound(rho_norm)
    }
}
