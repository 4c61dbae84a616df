//! Configurations that keep the tray level: joint ranges, wrapped joint-space
//! differences, the static contact test at rest, and a wrist solver that
//! levels the tray for given proximal joints. Shared by the random worlds
//! (start and goal) and the graph planner (its nodes).

use crate::dynamics::{object_wrench, RneaInput};
use crate::model::{BodyParams, Inertial, Model};
use crate::spatial::{mat_mul, rot_axis_angle, Float, Mat3, IDENTITY};
use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use std::f64::consts::PI;

/// Wrap an angle to `(−π, π]`.
pub fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

/// `to − from`, with continuous joints (no position limit) taken the short
/// way round.
pub fn joint_diff(model: &Model, from: &[f64], to: &[f64]) -> Vec<f64> {
    model
        .joints
        .iter()
        .zip(from.iter().zip(to))
        .map(|(j, (a, b))| if j.position_limit.is_none() { wrap_angle(b - a) } else { b - a })
        .collect()
}

/// `‖to − from‖∞` with continuous joints wrapped.
pub fn joint_distance(model: &Model, from: &[f64], to: &[f64]) -> f64 {
    joint_diff(model, from, to).iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Position ranges per joint: the limits shrunk by `margin`, or `[−π, π]`
/// for continuous joints.
pub fn joint_ranges(model: &Model, margin: f64) -> Vec<(f64, f64)> {
    model
        .joints
        .iter()
        .map(|j| match j.position_limit {
            Some((lo, hi)) => (lo + margin, hi - margin),
            None => (-PI, PI),
        })
        .collect()
}

/// Orientation of the contact frame (the object's frame) in the base frame.
///
/// # Panics
/// If the model has no object or `q` has the wrong length.
pub fn contact_rotation(model: &Model, q: &[f64]) -> Mat3 {
    assert_eq!(q.len(), model.dof(), "contact_rotation: one angle per joint");
    let o = model.object.as_ref().expect("contact_rotation: the model has no object");
    let mut r = IDENTITY;
    for (j, joint) in model.joints.iter().enumerate() {
        let (s, c) = q[j].sin_cos();
        r = mat_mul(&mat_mul(&r, &joint.origin_rotation), &rot_axis_angle(joint.axis, s, c));
    }
    mat_mul(&r, &o.rotation)
}

/// The base's "up" (the gravity-as-acceleration direction) in the contact
/// frame; the tray is level when its first two components vanish.
pub fn up_in_contact(model: &Model, q: &[f64]) -> [f64; 3] {
    let r = contact_rotation(model, q);
    let g = model.gravity;
    let n = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt().max(1e-300);
    std::array::from_fn(|c| (r[0][c] * g[0] + r[1][c] * g[1] + r[2][c] * g[2]) / n)
}

/// Parameter sets at which the static contact test is made: the nominal
/// parameters and vertices of the box in mass and COM (at rest the wrench
/// depends on nothing else; inertia stays nominal). Deterministic.
pub fn static_parameter_samples(model: &Model, vertices: usize) -> Vec<Vec<BodyParams<Float>>> {
    let mut out = vec![model.nominal_params(&Float)];
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(0x1e7e1);
    for v in 0..vertices {
        let inertials: Vec<Inertial> = model
            .bodies_nominal()
            .zip(model.bodies_box())
            .map(|(nom, b)| {
                // Vertices 0 and 1: every body at its lower / upper end.
                let mut pick = |lo: f64, hi: f64| match v {
                    0 => lo,
                    1 => hi,
                    _ if r.gen_bool(0.5) => lo,
                    _ => hi,
                };
                Inertial { mass: pick(b.mass.lo(), b.mass.hi()), com: std::array::from_fn(|k| pick(b.com.0[k].lo(), b.com.0[k].hi())), inertia: nom.inertia }
            })
            .collect();
        out.push(Model::params_from(&Float, &inertials));
    }
    out
}

/// How close to the static contact limits the object is at rest at `q`:
/// `max(‖f_xy‖ / (μ f_z), ‖n_xy‖ / (ρ f_z))` over the parameter sets, with
/// `μ`, `ρ` the lower ends of the model's intervals; `+∞` if some `f_z ≤ 0`.
/// The conditions hold with factor `c` iff the result is `≤ c`.
pub fn static_contact_ratio(model: &Model, params: &[Vec<BodyParams<Float>>], q: &[f64]) -> f64 {
    let n = model.dof();
    let zero = vec![0.0; n];
    let (mu, rho) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    let mut worst: f64 = 0.0;
    for p in params {
        let (f, m) = object_wrench(&Float, model, p, &RneaInput { q, qd: &zero, qd_aux: None, qdd: &zero, gravity: true });
        if !(f[2] > 0.0) {
            return f64::INFINITY;
        }
        let slip = f[0].hypot(f[1]) / (mu * f[2]);
        let tip = m[0].hypot(m[1]) / (rho * f[2]);
        worst = worst.max(slip).max(tip);
    }
    worst
}

/// `true` if every collision box except the base's lies at least `clearance`
/// above the floor `z = 0` (all eight corners).
pub fn above_floor(model: &Model, q: &[f64], clearance: f64) -> bool {
    let frames = crate::dynamics::frame_poses(model, q);
    model.collision_boxes.iter().filter(|b| b.link != model.base_link).all(|b| {
        let Some(f) = frames.iter().find(|f| f.link == b.link) else { return true };
        let zc = f.p[2] + (0..3).map(|c| f.r[2][c] * b.center[c]).sum::<f64>();
        let ext: f64 = (0..3).map(|c| (f.r[2][c] * b.half_extents[c]).abs()).sum();
        zc - ext >= clearance
    })
}

/// Solve the wrist joints `n−3`, `n−2` (joints 5 and 6 of a 7-joint arm) so
/// that the tray is level, by damped Newton on the horizontal components of
/// "up" in the contact frame, from the values in `q`. Returns `false` if it
/// does not converge, leaves `ranges`, or ends upside down.
pub fn level_wrist(model: &Model, q: &mut [f64], ranges: &[(f64, f64)]) -> bool {
    let n = model.dof();
    if n < 3 || !model.has_object() {
        return false;
    }
    let (a, b) = (n - 3, n - 2);
    let clamp = |j: usize, x: f64| if model.joints[j].position_limit.is_some() { x.clamp(ranges[j].0, ranges[j].1) } else { wrap_angle(x) };
    for _ in 0..40 {
        let u = up_in_contact(model, q);
        let res = [u[0], u[1]];
        if res[0].hypot(res[1]) < 1e-10 {
            break;
        }
        let h = 1e-6;
        let mut jac = [[0.0; 2]; 2];
        for (col, &j) in [a, b].iter().enumerate() {
            let x = q[j];
            q[j] = x + h;
            let up = up_in_contact(model, q);
            q[j] = x;
            jac[0][col] = (up[0] - u[0]) / h;
            jac[1][col] = (up[1] - u[1]) / h;
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if det.abs() < 1e-12 {
            return false;
        }
        let dx = [(jac[1][1] * res[0] - jac[0][1] * res[1]) / det, (-jac[1][0] * res[0] + jac[0][0] * res[1]) / det];
        let len = dx[0].hypot(dx[1]);
        let s = if len > 0.5 { 0.5 / len } else { 1.0 };
        q[a] = clamp(a, q[a] - s * dx[0]);
        q[b] = clamp(b, q[b] - s * dx[1]);
    }
    let u = up_in_contact(model, q);
    u[0].hypot(u[1]) < 1e-8 && u[2] > 0.0 && in_ranges(model, q, ranges)
}

/// `true` if every limited joint lies in its range.
pub fn in_ranges(model: &Model, q: &[f64], ranges: &[(f64, f64)]) -> bool {
    model.joints.iter().zip(q.iter().zip(ranges)).all(|(j, (x, (lo, hi)))| j.position_limit.is_none() || (*lo..=*hi).contains(x))
}

/// What a level configuration must satisfy.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LevelSettings {
    /// Position limits are shrunk by this much (rad).
    pub limit_margin: f64,
    /// The static conditions must hold with this factor: `‖f_xy‖ ≤ c μ f_z`, `‖n_xy‖ ≤ c ρ f_z`.
    pub contact_factor: f64,
    /// Every collision box (except the base's) at least this high above the floor (m).
    pub floor_clearance: f64,
    /// Parameter-box vertices (besides the nominal) at which the contact test is made.
    pub vertices: usize,
}

impl Default for LevelSettings {
    fn default() -> Self {
        LevelSettings { limit_margin: 0.1, contact_factor: 0.5, floor_clearance: 0.02, vertices: 8 }
    }
}

/// Samples level configurations of one model.
#[derive(Clone, Debug)]
pub struct LevelSampler {
    pub settings: LevelSettings,
    pub ranges: Vec<(f64, f64)>,
    pub params: Vec<Vec<BodyParams<Float>>>,
}

impl LevelSampler {
    pub fn new(model: &Model, settings: &LevelSettings) -> Self {
        LevelSampler { settings: settings.clone(), ranges: joint_ranges(model, settings.limit_margin), params: static_parameter_samples(model, settings.vertices) }
    }

    /// `true` if `q` is in range, level within the contact factor at every
    /// parameter sample, and above the floor.
    pub fn accepts(&self, model: &Model, q: &[f64]) -> bool {
        in_ranges(model, q, &self.ranges) && static_contact_ratio(model, &self.params, q) <= self.settings.contact_factor && above_floor(model, q, self.settings.floor_clearance)
    }

    /// One attempt: the non-wrist joints uniformly in range (or, with
    /// `around = (q0, d)`, within `d` of `q0`, clamped), the wrist solved from
    /// a few starting points. `None` if no level configuration is accepted.
    pub fn sample(&self, model: &Model, r: &mut impl Rng, around: Option<(&[f64], f64)>) -> Option<Vec<f64>> {
        let n = model.dof();
        if n < 3 {
            return None;
        }
        let wrist = [n - 3, n - 2];
        let mut q: Vec<f64> = (0..n)
            .map(|j| {
                let (lo, hi) = self.ranges[j];
                match around {
                    Some((q0, d)) => {
                        let x = q0[j] + r.gen_range(-d..=d);
                        if model.joints[j].position_limit.is_some() {
                            x.clamp(lo, hi)
                        } else {
                            wrap_angle(x)
                        }
                    }
                    None => r.gen_range(lo..=hi),
                }
            })
            .collect();
        for attempt in 0..4 {
            for &j in &wrist {
                let (lo, hi) = self.ranges[j];
                q[j] = match (attempt, around) {
                    (0, Some((q0, _))) => q0[j],
                    _ => r.gen_range(lo..=hi),
                };
            }
            let mut x = q.clone();
            if level_wrist(model, &mut x, &self.ranges) && self.accepts(model, &x) {
                return Some(x);
            }
        }
        None
    }
}
