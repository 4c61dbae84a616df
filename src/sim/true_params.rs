//! The true system a trial simulates: inertial parameters of every body and
//! contact parameters, drawn once per trial from the model's intervals.

use crate::model::{BodyParams, Inertial, Model};
use crate::spatial::{Float, Mat3, Vec3};
use rand::Rng;

/// True parameters (float) of every body and of the contact.
#[derive(Clone, Debug)]
pub struct TrueSystem {
    pub params: Vec<BodyParams<Float>>,
    pub mu_s: f64,
    pub patch_radius: f64,
    pub inertials: Vec<Inertial>,
}

/// One body's true parameters, for `summary.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrueBody {
    pub name: String,
    pub mass: f64,
    pub com: Vec3,
    pub inertia: Mat3,
}

/// `true_parameters` of `summary.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrueParameters {
    pub bodies: Vec<TrueBody>,
    pub mu_s: f64,
    pub patch_radius: f64,
}

/// `true` if the symmetric 3×3 matrix is positive semidefinite (every
/// principal minor non-negative).
pub fn is_psd(m: &Mat3) -> bool {
    let d = [m[0][0], m[1][1], m[2][2]];
    let minor = |i: usize, j: usize| m[i][i] * m[j][j] - m[i][j] * m[j][i];
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    d.iter().all(|&x| x >= 0.0) && minor(0, 1) >= 0.0 && minor(0, 2) >= 0.0 && minor(1, 2) >= 0.0 && det >= 0.0
}

fn pick(r: &mut impl Rng, lo: f64, hi: f64, vertex: bool) -> f64 {
    if vertex {
        if r.gen_bool(0.5) {
            lo
        } else {
            hi
        }
    } else if hi > lo {
        r.gen_range(lo..=hi)
    } else {
        lo
    }
}

/// Draw the true system: every body's mass, COM and inertia (upper triangle,
/// mirrored) uniformly in its interval box, or at a random vertex of it when
/// `vertex`; an inertia that is not positive semidefinite is redrawn (after
/// 1000 failures the nominal inertia is kept); `μ_s` and the patch radius
/// uniformly in the contact intervals (vertices likewise).
pub fn sample_true_system(model: &Model, r: &mut impl Rng, vertex: bool) -> TrueSystem {
    let inertials: Vec<Inertial> = model
        .bodies_nominal()
        .zip(model.bodies_box())
        .map(|(nom, b)| {
            let mass = pick(r, b.mass.lo(), b.mass.hi(), vertex);
            let com = std::array::from_fn(|k| pick(r, b.com.0[k].lo(), b.com.0[k].hi(), vertex));
            let mut inertia = nom.inertia;
            for _ in 0..1000 {
                let mut m = [[0.0; 3]; 3];
                for i in 0..3 {
                    for j in i..3 {
                        let iv = b.inertia.0[i][j];
                        m[i][j] = pick(r, iv.lo(), iv.hi(), vertex);
                        m[j][i] = m[i][j];
                    }
                }
                if is_psd(&m) {
                    inertia = m;
                    break;
                }
            }
            Inertial { mass, com, inertia }
        })
        .collect();
    let c = model.contact;
    let mu_s = pick(r, c.mu_s.lo(), c.mu_s.hi(), vertex);
    let patch_radius = pick(r, c.patch_radius.lo(), c.patch_radius.hi(), vertex);
    TrueSystem { params: Model::params_from(&Float, &inertials), mu_s, patch_radius, inertials }
}

impl TrueSystem {
    /// The nominal system (nominal inertials, lower contact ends).
    pub fn nominal(model: &Model) -> TrueSystem {
        let inertials: Vec<Inertial> = model.bodies_nominal().cloned().collect();
        TrueSystem { params: Model::params_from(&Float, &inertials), mu_s: model.contact.mu_s.lo(), patch_radius: model.contact.patch_radius.lo(), inertials }
    }

    /// The summary written to `summary.json` (`true_parameters`).
    pub fn summary(&self, model: &Model) -> TrueParameters {
        let names = model.joints.iter().map(|j| j.body_name.clone()).chain(model.object.iter().map(|o| o.link_name.clone()));
        TrueParameters {
            bodies: names.zip(&self.inertials).map(|(name, i)| TrueBody { name, mass: i.mass, com: i.com, inertia: i.inertia }).collect(),
            mu_s: self.mu_s,
            patch_radius: self.patch_radius,
        }
    }
}
