//! Which collision boxes may come near an obstacle over one time interval, by
//! interval forward kinematics over the interval's joint-state box (MATH §7):
//! a box whose enclosing axis-aligned box misses every obstacle's bounding
//! box is collision-free for every plan and tracking error in the interval,
//! so its polynomial-zonotope occupancy (the expensive part) is not needed.
//!
//! Frame poses `p_j = p_{j−1} + R_{j−1} t_j`, `R_j = R_{j−1} O_j Rot_j(q_j)`
//! are enclosed by interval arithmetic over `q_j ∈ Q_j` (outward rounding,
//! sound sin/cos), so every true pose lies in its interval pose. A point
//! `p + R (c + H y)` with `|y_c| ≤ 1` has coordinate `r` in
//! `(p + R c)_r ± Σ_c |R_rc| h_c`. Proof: `proofs/occupancy_screen.md`.

use crate::constraints::BoxObstacle;
use crate::dynamics::frame_poses_in;
use crate::interval::round::{add_up_nonneg, mul_up_nonneg};
use crate::interval::{IVec3, Interval};
use crate::model::Model;
use crate::spatial::Intervals;

/// For every collision box of `model` (in order): may it meet an obstacle
/// for some joint state in the box `q`? `false` is a proof that it cannot;
/// a box on a link that is not a body frame is always `true`.
///
/// # Panics
/// If `q` does not have one interval per joint.
#[track_caller]
pub fn boxes_near_obstacles(model: &Model, q: &[Interval], obstacles: &[BoxObstacle]) -> Vec<bool> {
    assert_eq!(q.len(), model.dof(), "boxes_near_obstacles: one interval per joint");
    if obstacles.is_empty() {
        return vec![false; model.collision_boxes.len()];
    }
    let hulls: Vec<[Interval; 3]> = obstacles.iter().map(BoxObstacle::bounding_box).collect();
    let poses = frame_poses_in(&Intervals, model, q);
    model
        .collision_boxes
        .iter()
        .map(|b| {
            let Some((_, pb, rb)) = poses.iter().find(|(name, _, _)| *name == b.link) else { return true };
            let centre = *pb + *rb * IVec3::from_f64(b.center);
            let hull: [Interval; 3] = std::array::from_fn(|row| {
                let reach = (0..3).fold(0.0, |acc, c| add_up_nonneg(acc, mul_up_nonneg(rb.0[row][c].mag(), b.half_extents[c])));
                centre.0[row] + Interval::centered(0.0, reach)
            });
            hulls.iter().any(|h| (0..3).all(|c| hull[c].intersection(h[c]).is_some()))
        })
        .collect()
}
