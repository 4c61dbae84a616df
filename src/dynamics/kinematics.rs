//! Float forward kinematics: the pose of every body frame (and the object's
//! contact frame) in the base frame, with the same joint formula as the RNEA
//! (`R_j = O_j · Rot(axis_j, q_j)`, Rodrigues with the stored axis).

use crate::model::Model;
use crate::spatial::{mat_mul, mat_vec, rot_axis_angle, Mat3, Vec3, IDENTITY};

/// A frame's origin and orientation in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePose {
    /// The link the frame belongs to (base, a body, or the object).
    pub link: String,
    pub p: Vec3,
    pub r: Mat3,
}

/// Poses of the base, every body and the object at configuration `q`.
///
/// # Panics
/// If `q.len() != model.dof()`.
#[track_caller]
pub fn frame_poses(model: &Model, q: &[f64]) -> Vec<FramePose> {
    assert_eq!(q.len(), model.dof(), "frame_poses: one angle per joint");
    let mut out = vec![FramePose { link: model.base_link.clone(), p: [0.0; 3], r: IDENTITY }];
    let (mut p, mut r) = ([0.0; 3], IDENTITY);
    for (j, joint) in model.joints.iter().enumerate() {
        let t = mat_vec(&r, &joint.origin_translation);
        p = [p[0] + t[0], p[1] + t[1], p[2] + t[2]];
        let (s, c) = q[j].sin_cos();
        r = mat_mul(&mat_mul(&r, &joint.origin_rotation), &rot_axis_angle(joint.axis, s, c));
        out.push(FramePose { link: joint.body_name.clone(), p, r });
    }
    if let Some(o) = &model.object {
        let t = mat_vec(&r, &o.translation);
        out.push(FramePose { link: o.link_name.clone(), p: [p[0] + t[0], p[1] + t[1], p[2] + t[2]], r: mat_mul(&r, &o.rotation) });
    }
    out
}
