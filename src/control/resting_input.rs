//! Bound on the input the robust controller applies while it holds a pose:
//! the desired trajectory at rest at `q_d` (`q̇_d = q̈_d = 0`), the true state
//! anywhere in the tracking-error box of Lemma 5.
//!
//! With `e = q_d − q`, `|e_j| ≤ ε_p` and `|ė_j| ≤ ε_v`, the controller's
//! signals lie in `q ∈ q_d ± ε_p`, `q̇ ∈ ±ε_v`, `q̇_a = K_r e ∈ ±K_r ε_p`,
//! `q̈_a = K_r ė ∈ ±K_r ε_v`. The applied input is `fl(τ_nom) + v`: the
//! interval RNEA of the nominal model over that box encloses `τ_nom`, the
//! float evaluation is within the checked `ROUNDING_ALLOWANCE`, and
//! `|v_j| ≤ ‖ρ‖ + α ε (σ_M − σ_m)/2` (`TrackingBounds::robust_input_bound`)
//! with `ρ` bounded over the same box, plus the rounding of `λ r/‖r‖`
//! (one more allowance): `TrackingBounds::applied_input_radius`, as the
//! reachable sets bound the input. Proof: `proofs/control_input_bound.md`, "Holding a
//! pose".
//!
//! The world generator uses it to keep starts and goals the controller can
//! hold within the motors' limits; a pose that fails it cannot start any
//! certified plan.

use super::mismatch::MismatchBound;
use super::tracking::TrackingBounds;
use crate::dynamics::{rnea, RneaInput};
use crate::interval::round::{add_up, mul_up, sqrt_up};
use crate::interval::Interval;
use crate::model::Model;
use crate::spatial::Intervals;

/// Upper bounds on `|u_j|` for every state in the tracking-error box around
/// the rest pose `q_d` and every parameter in the model's box.
///
/// # Panics
/// If `q_d.len()` is not the model's number of joints.
#[track_caller]
pub fn resting_input_bound(model: &Model, bounds: &TrackingBounds, mismatch: &MismatchBound, q_d: &[f64]) -> Vec<f64> {
    let n = model.dof();
    assert_eq!(q_d.len(), n, "resting_input_bound: one value per joint");
    let ball = |r: f64| Interval::new(-r, r).expect("a radius is non-negative");
    let kr = bounds.gains.k_r;
    let q: Vec<Interval> = q_d.iter().map(|&x| Interval::point(x) + ball(bounds.eps_p)).collect();
    let qd = vec![ball(bounds.eps_v); n];
    let qd_aux = vec![ball(mul_up(kr, bounds.eps_p)); n];
    let qdd_aux = vec![ball(mul_up(kr, bounds.eps_v)); n];
    let nominal = model.nominal_params(&Intervals);
    let tau = rnea(&Intervals, model, &nominal, &RneaInput { q: &q, qd: &qd, qd_aux: Some(&qd_aux), qdd: &qdd_aux, gravity: true }).tau;
    let rho = mismatch.rho(&q, &qd, &qd_aux, &qdd_aux);
    let rho_norm = sqrt_up(rho.iter().fold(0.0, |acc, &x| add_up(acc, mul_up(x, x))));
    let radius = bounds.applied_input_radius(rho_norm);
    tau.iter().map(|t| add_up(t.mag(), radius)).collect()
}

/// `max_j resting_input_bound_j / torque_limit_j`: the share of the tightest
/// motor that holding `q_d` may take (`+∞` if a limit is not positive).
pub fn resting_input_ratio(model: &Model, bounds: &TrackingBounds, mismatch: &MismatchBound, q_d: &[f64]) -> f64 {
    resting_input_bound(model, bounds, mismatch, q_d)
        .iter()
        .zip(&model.joints)
        .map(|(u, j)| if j.torque_limit > 0.0 { u / j.torque_limit } else { f64::INFINITY })
        .fold(0.0, f64::max)
}
