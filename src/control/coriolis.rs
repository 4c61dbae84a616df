//! `c̄ ≥ ‖C(q, q̇)‖₂` over a box of states and the parameter box, the
//! constant of the executed-acceleration bound (MATH §5a). Proof:
//! `proofs/control_acceleration_bound.md`.

use crate::dynamics::{rnea, RneaInput};
use crate::interval::round::{add_up, mul_up, sqrt_up};
use crate::interval::Interval;
use crate::model::Model;
use crate::spatial::Intervals;

/// `C x` is the RNEA with `q̇_a = x`, `q̈_a = 0`, no gravity, on the model
/// without damping (armature multiplies `q̈_a = 0`); one interval evaluation
/// over `x ∈ [−1, 1]^n` bounds every row's absolute sum `s_j ≥ Σ_i |C_ji|`,
/// and `‖C r‖₂ ≤ ‖s‖₂ ‖r‖_∞ ≤ ‖s‖₂ ‖r‖₂`.
pub fn coriolis_norm_bound(model: &Model, q: &[Interval], qd: &[Interval]) -> f64 {
    let mut m = model.clone();
    m.joints.iter_mut().for_each(|j| j.damping = 0.0);
    let p = m.interval_params(&Intervals);
    let n = m.dof();
    let zero = vec![Interval::ZERO; n];
    let unit = vec![Interval::UNIT; n];
    let rows = rnea(&Intervals, &m, &p, &RneaInput { q, qd, qd_aux: Some(&unit), qdd: &zero, gravity: false }).tau;
    sqrt_up(rows.iter().fold(0.0, |acc, c| add_up(acc, mul_up(c.mag(), c.mag()))))
}
