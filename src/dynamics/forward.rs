//! Bias forces, gravity torques and forward dynamics (floats), for the
//! simulator and the controller. Forward dynamics solves `M q̈ = τ − b`
//! with faer's Cholesky factorisation.

use super::{crba, rnea, RneaInput};
use crate::error::{Error, Result};
use crate::model::{BodyParams, Model};
use crate::spatial::Float;
use faer::linalg::solvers::Solve;

/// `C(q, q̇) q̇ + G(q)` (plus damping) at the given parameters.
pub fn bias_forces(model: &Model, params: &[BodyParams<Float>], q: &[f64], qd: &[f64]) -> Vec<f64> {
    let zero = vec![0.0; model.dof()];
    rnea(&Float, model, params, &RneaInput { q, qd, qd_aux: None, qdd: &zero, gravity: true }).tau
}

/// `G(q)`.
pub fn gravity_torques(model: &Model, params: &[BodyParams<Float>], q: &[f64]) -> Vec<f64> {
    let zero = vec![0.0; model.dof()];
    rnea(&Float, model, params, &RneaInput { q, qd: &zero, qd_aux: None, qdd: &zero, gravity: true }).tau
}

/// `q̈ = M(q)⁻¹ (τ − C q̇ − G)`.
///
/// # Errors
/// `Domain` if the mass matrix is not positive definite (a massless chain
/// without armature).
pub fn forward_dynamics(model: &Model, params: &[BodyParams<Float>], q: &[f64], qd: &[f64], tau: &[f64]) -> Result<Vec<f64>> {
    let n = model.dof();
    let m = crba(&Float, model, params, q);
    let b = bias_forces(model, params, q, qd);
    let mat = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i][j]);
    let rhs = faer::Mat::<f64>::from_fn(n, 1, |i, _| tau[i] - b[i]);
    let llt = mat.llt(faer::Side::Lower).map_err(|_| Error::domain("mass matrix is not positive definite"))?;
    let x = llt.solve(&rhs);
    Ok((0..n).map(|i| x[(i, 0)]).collect())
}
