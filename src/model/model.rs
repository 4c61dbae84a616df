//! The robot model: an immutable, validated serial chain of revolute joints
//! (fixed joints merged away), optionally ending in the carried object.
//! Computed quantities live in the algorithms' own workspaces, never here.

use crate::interval::{IMat3, IVec3, Interval};
use crate::spatial::{Algebra, Mat3, Vec3};

/// Inertial parameters of one rigid body in its own frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Inertial {
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, in the body frame.
    pub inertia: Mat3,
}

impl Inertial {
    pub const ZERO: Inertial = Inertial { mass: 0.0, com: [0.0; 3], inertia: [[0.0; 3]; 3] };
}

/// Interval inertial parameters (the uncertainty box of one body).
#[derive(Clone, Debug, PartialEq)]
pub struct InertialBox {
    pub mass: Interval,
    pub com: IVec3,
    pub inertia: IMat3,
}

/// A revolute joint and the body it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    /// The child link's name (the body this joint moves).
    pub body_name: String,
    /// Rotation of the joint frame at `q = 0` in the parent body frame.
    pub origin_rotation: Mat3,
    /// Origin of the joint frame in the parent body frame.
    pub origin_translation: Vec3,
    /// Unit rotation axis in the joint frame.
    pub axis: Vec3,
    /// `None` for continuous joints.
    pub position_limit: Option<(f64, f64)>,
    pub velocity_limit: f64,
    /// Torque limit used for planning.
    pub torque_limit: f64,
    pub armature: f64,
    pub damping: f64,
    /// Nominal inertial parameters of the body (fixed children merged in).
    pub inertial: Inertial,
    pub uncertainty: InertialBox,
}

/// The carried object: attached to the last arm body by a fixed joint whose
/// frame is the contact frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub link_name: String,
    pub joint_name: String,
    /// Contact frame in the last arm body's frame.
    pub rotation: Mat3,
    pub translation: Vec3,
    pub inertial: Inertial,
    pub uncertainty: InertialBox,
}

/// Contact parameters, as intervals (planning uses the lower ends).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub mu_s: Interval,
    pub patch_radius: Interval,
}

impl Default for Contact {
    fn default() -> Self {
        Contact { mu_s: Interval::point(0.6), patch_radius: Interval::point(0.029) }
    }
}

/// An axis-aligned box in a link frame, for collision checking.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CollisionBox {
    pub link: String,
    pub center: Vec3,
    pub half_extents: Vec3,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    /// Where the model came from (file path or `builtin`), for messages.
    pub source: String,
    pub base_link: String,
    pub joints: Vec<Joint>,
    pub object: Option<Object>,
    pub contact: Contact,
    pub collision_boxes: Vec<CollisionBox>,
    /// Gravity as an upward acceleration of the base, in the base frame.
    pub gravity: Vec3,
}

/// Inertial parameters of every body in some algebra: bodies `0..n` are the
/// arm links, body `n` (if present) is the object.
#[derive(Clone, Debug)]
pub struct BodyParams<A: Algebra> {
    pub mass: A::S,
    pub com: A::V,
    pub inertia: A::M,
}

impl Model {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    pub fn has_object(&self) -> bool {
        self.object.is_some()
    }

    /// Nominal parameters in the algebra (points).
    pub fn nominal_params<A: Algebra>(&self, alg: &A) -> Vec<BodyParams<A>> {
        self.bodies_nominal()
            .map(|i| BodyParams {
                mass: alg.s_param(Interval::point(i.mass)),
                com: alg.v_param(&IVec3::from_f64(i.com)),
                inertia: alg.m_param(&IMat3::from_f64(i.inertia)),
            })
            .collect()
    }

    /// The uncertainty box in the algebra.
    pub fn interval_params<A: Algebra>(&self, alg: &A) -> Vec<BodyParams<A>> {
        self.bodies_box()
            .map(|b| BodyParams { mass: alg.s_param(b.mass), com: alg.v_param(&b.com), inertia: alg.m_param(&b.inertia) })
            .collect()
    }

    /// Float parameters from explicit inertials (e.g. sampled true parameters).
    pub fn params_from<A: Algebra>(alg: &A, inertials: &[Inertial]) -> Vec<BodyParams<A>> {
        inertials
            .iter()
            .map(|i| BodyParams {
                mass: alg.s_param(Interval::point(i.mass)),
                com: alg.v_param(&IVec3::from_f64(i.com)),
                inertia: alg.m_param(&IMat3::from_f64(i.inertia)),
            })
            .collect()
    }

    pub fn bodies_nominal(&self) -> impl Iterator<Item = &Inertial> {
        self.joints.iter().map(|j| &j.inertial).chain(self.object.iter().map(|o| &o.inertial))
    }

    pub fn bodies_box(&self) -> impl Iterator<Item = &InertialBox> {
        self.joints.iter().map(|j| &j.uncertainty).chain(self.object.iter().map(|o| &o.uncertainty))
    }

    pub fn armature(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.armature).collect()
    }
}

impl Model {
    /// A digest of everything the dynamics depend on (kinematics, inertials,
    /// uncertainty, armature, damping, limits), FNV-1a over the numbers' bits
    /// in a fixed order. Certificates record it to notice a changed model.
    pub fn digest(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: f64| {
            for b in x.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        let inertial = |i: &Inertial, b: &InertialBox, eat: &mut dyn FnMut(f64)| {
            eat(i.mass);
            i.com.iter().for_each(|&x| eat(x));
            i.inertia.iter().flatten().for_each(|&x| eat(x));
            eat(b.mass.lo());
            eat(b.mass.hi());
            b.com.0.iter().for_each(|x| {
                eat(x.lo());
                eat(x.hi())
            });
            b.inertia.0.iter().flatten().for_each(|x| {
                eat(x.lo());
                eat(x.hi())
            });
        };
        for j in &self.joints {
            j.origin_rotation.iter().flatten().for_each(|&x| eat(x));
            j.origin_translation.iter().for_each(|&x| eat(x));
            j.axis.iter().for_each(|&x| eat(x));
            let (lo, hi) = j.position_limit.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            for x in [lo, hi, j.velocity_limit, j.torque_limit, j.armature, j.damping] {
                eat(x);
            }
            inertial(&j.inertial, &j.uncertainty, &mut eat);
        }
        if let Some(o) = &self.object {
            o.rotation.iter().flatten().for_each(|&x| eat(x));
            o.translation.iter().for_each(|&x| eat(x));
            inertial(&o.inertial, &o.uncertainty, &mut eat);
        }
        self.gravity.iter().for_each(|&x| eat(x));
        format!("{h:016x}")
    }

    /// A digest of what planning adds to the dynamics: contact parameters and
    /// collision boxes (FNV-1a, as [`Model::digest`]).
    pub fn planning_digest(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |bytes: &[u8]| {
            for &b in bytes {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for x in [self.contact.mu_s.lo(), self.contact.mu_s.hi(), self.contact.patch_radius.lo(), self.contact.patch_radius.hi()] {
            eat(&x.to_bits().to_le_bytes());
        }
        for b in &self.collision_boxes {
            eat(b.link.as_bytes());
            eat(&[0]);
            b.center.iter().chain(&b.half_extents).for_each(|x| eat(&x.to_bits().to_le_bytes()));
        }
        format!("{h:016x}")
    }
}

impl Model {
    /// The same model with every body's mass and inertia uncertain by `±u`
    /// (relative; `u = 0` gives the exact nominal model). COM boxes are kept.
    ///
    /// # Errors
    /// `Input` unless `0 ≤ u < 1`.
    pub fn with_relative_uncertainty(&self, u: f64) -> crate::Result<Model> {
        if !(u.is_finite() && (0.0..1.0).contains(&u)) {
            return Err(crate::Error::input(format!("--uncertainty: {u} must be in [0, 1)")));
        }
        let rel = |x: f64| {
            if u == 0.0 {
                return Interval::point(x);
            }
            let (a, b) = (x * (1.0 - u), x * (1.0 + u));
            Interval::new(a.min(b).next_down(), a.max(b).next_up()).expect("finite parameter")
        };
        let mut m = self.clone();
        let apply = |i: &Inertial, b: &mut InertialBox| {
            b.mass = rel(i.mass);
            b.inertia = IMat3(i.inertia.map(|row| row.map(rel)));
        };
        for j in &mut m.joints {
            apply(&j.inertial, &mut j.uncertainty);
        }
        if let Some(o) = &mut m.object {
            apply(&o.inertial, &mut o.uncertainty);
        }
        Ok(m)
    }
}
