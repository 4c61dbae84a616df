//! Forward kinematics: the pose of every body frame (and the object's
//! contact frame) in the base frame, with the same joint formula as the RNEA
//! (`R_j = O_j · Rot(axis_j, q_j)`, Rodrigues with the stored axis), in any
//! algebra with matrix products (floats; intervals, where every operation
//! rounds outward and so encloses the true pose over a box of angles).

use crate::model::Model;
use crate::spatial::{Float, MatAlgebra, Mat3, Vec3, IDENTITY};

/// A frame's origin and orientation in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePose {
    /// The link the frame belongs to (base, a body, or the object).
    pub link: String,
    pub p: Vec3,
    pub r: Mat3,
}

/// Poses `(link, p, R)` of the base, every body and the object at joint
/// values `q` in algebra `alg`:
/// `p_j = p_{j−1} + R_{j−1} t_j`, `R_j = (R_{j−1} O_j) Rot(a_j, q_j)`.
///
/// # Panics
/// If `q.len() != model.dof()`.
#[track_caller]
pub fn frame_poses_in<'m, A: MatAlgebra>(alg: &A, model: &'m Model, q: &[A::S]) -> Vec<(&'m str, A::V, A::M)> {
    assert_eq!(q.len(), model.dof(), "frame_poses: one angle per joint");
    let (mut p, mut r) = (alg.v_const([0.0; 3]), alg.m_const(IDENTITY));
    let mut out = vec![(model.base_link.as_str(), p.clone(), r.clone())];
    for (j, joint) in model.joints.iter().enumerate() {
        p = alg.v_add(&p, &alg.m_vec(&r, &alg.v_const(joint.origin_translation)));
        r = alg.m_mul(&alg.m_mul(&r, &alg.m_const(joint.origin_rotation)), &alg.rotation(joint.axis, &q[j], j));
        out.push((joint.body_name.as_str(), p.clone(), r.clone()));
    }
    if let Some(o) = &model.object {
        out.push((o.link_name.as_str(), alg.v_add(&p, &alg.m_vec(&r, &alg.v_const(o.translation))), alg.m_mul(&r, &alg.m_const(o.rotation))));
    }
    out
}

/// Poses of the base, every body and the object at configuration `q`
/// (floating point).
///
/// # Panics
/// If `q.len() != model.dof()`.
#[track_caller]
pub fn frame_poses(model: &Model, q: &[f64]) -> Vec<FramePose> {
    frame_poses_in(&Float, model, q).into_iter().map(|(link, p, r)| FramePose { link: link.to_string(), p, r }).collect()
}
