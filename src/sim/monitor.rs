//! What the simulator watches on the true system: relative motion of the
//! object (Lemma 4: separation, slip, tip), collisions with obstacles, and
//! joint position, velocity and input limits.

use super::true_params::TrueSystem;
use crate::constraints::{any_obstacle_overlapping, BoxObstacle};
use crate::dynamics::{object_wrench, RneaInput};
use crate::model::Model;
use crate::spatial::Float;

/// The kind of the first violation (`summary.json`: `violation.kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    Separation,
    Slip,
    Tip,
    Collision,
    JointPosition,
    JointVelocity,
    Torque,
}

impl ViolationKind {
    pub const ALL: [ViolationKind; 7] = [Self::Separation, Self::Slip, Self::Tip, Self::Collision, Self::JointPosition, Self::JointVelocity, Self::Torque];

    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Separation => "separation",
            Self::Slip => "slip",
            Self::Tip => "tip",
            Self::Collision => "collision",
            Self::JointPosition => "joint_position",
            Self::JointVelocity => "joint_velocity",
            Self::Torque => "torque",
        }
    }
}

impl std::fmt::Display for ViolationKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The contact wrench `(force, moment)` the tray exerts on the object at
/// the true parameters, in the contact frame.
pub fn true_contact_wrench(model: &Model, sys: &TrueSystem, q: &[f64], qd: &[f64], qdd: &[f64]) -> ([f64; 3], [f64; 3]) {
    object_wrench(&Float, model, &sys.params, &RneaInput { q, qd, qd_aux: None, qdd, gravity: true })
}

/// The first violated condition at one state of the true system, in the
/// order: separation (`f_z ≤ 0`), slip (`‖f_xy‖ > μ f_z`), tip
/// (`‖n_xy‖ > ρ f_z`), collision of a model collision box with an obstacle
/// (exact float separating-axis test), joint position outside its limits,
/// `|q̇| >` velocity limit, `|u| >` torque limit. `None` if all hold.
/// Contact conditions are checked only if the model has an object.
///
/// # Panics
/// If a vector's length is not the model's joint count.
#[track_caller]
pub fn check_state(model: &Model, sys: &TrueSystem, obstacles: &[BoxObstacle], q: &[f64], qd: &[f64], qdd: &[f64], u: &[f64]) -> Option<ViolationKind> {
    let n = model.dof();
    assert!(q.len() == n && qd.len() == n && qdd.len() == n && u.len() == n, "check_state: one value per joint");
    if model.has_object() {
        let (f, m) = true_contact_wrench(model, sys, q, qd, qdd);
        if !(f[2] > 0.0) {
            return Some(ViolationKind::Separation);
        }
        if f[0].hypot(f[1]) > sys.mu_s * f[2] {
            return Some(ViolationKind::Slip);
        }
        if m[0].hypot(m[1]) > sys.patch_radius * f[2] {
            return Some(ViolationKind::Tip);
        }
    }
    if any_obstacle_overlapping(model, q, obstacles) {
        return Some(ViolationKind::Collision);
    }
    for (j, joint) in model.joints.iter().enumerate() {
        if let Some((lo, hi)) = joint.position_limit {
            if !(lo..=hi).contains(&q[j]) {
                return Some(ViolationKind::JointPosition);
            }
        }
    }
    if model.joints.iter().zip(qd).any(|(j, v)| !(v.abs() <= j.velocity_limit)) {
        return Some(ViolationKind::JointVelocity);
    }
    if model.joints.iter().zip(u).any(|(j, t)| !(t.abs() <= j.torque_limit)) {
        return Some(ViolationKind::Torque);
    }
    None
}
