//! Bound on the model mismatch `w = τ(x; Δ) − τ_nom(x)` (MATH §4).
//!
//! The RNEA is linear in each body's mass and rotational inertia when the
//! centres of mass are fixed, and armature and damping do not depend on `Δ`,
//! so `τ(x; Δ) − τ(x; Δ₀)` is exactly the RNEA *without armature and damping*
//! evaluated at the parameter deviation `Δ − Δ₀`. Its interval evaluation over
//! the deviation box (which contains 0 and is only a few percent wide) is far
//! tighter than the difference of two interval evaluations, and it is
//! inclusion-isotone in the state: the bound at a state box covers the bound
//! at every point of it. The float rounding of the applied `τ_nom` is covered
//! by a fixed allowance that the controller checks at run time.
//! Proof: `proofs/control_mismatch.md`.

use crate::dynamics::{rnea_shared_kinematics, RneaInput};
use crate::interval::{IMat3, IVec3, Interval};
use crate::model::{BodyParams, Model};
use crate::spatial::Intervals;

/// Allowance for `|fl(τ_nom) − τ_nom|` (N·m); the controller verifies it.
pub const ROUNDING_ALLOWANCE: f64 = 1e-9;

pub struct MismatchBound {
    /// The model without armature and damping (linear part only), or the
    /// full model for the fallback.
    linear_model: Model,
    deviation: Vec<BodyParams<Intervals>>,
    /// Fallback when centres of mass are uncertain: `[τ](X; [Δ]) − [τ](X; Δ₀)`.
    fallback: Option<(Vec<BodyParams<Intervals>>, Vec<BodyParams<Intervals>>)>,
    full_model: Model,
}

fn centred(iv: Interval, nominal: f64) -> Interval {
    iv - Interval::point(nominal)
}

impl MismatchBound {
    pub fn new(model: &Model) -> Self {
        let mut linear_model = model.clone();
        for j in &mut linear_model.joints {
            j.armature = 0.0;
            j.damping = 0.0;
        }
        // The linear route needs each centre of mass known exactly and equal
        // to the nominal one.
        let com_exact = model.bodies_nominal().zip(model.bodies_box()).all(|(n, b)| (0..3).all(|k| b.com.0[k].is_point() && b.com.0[k].lo() == n.com[k]));
        let deviation = model
            .bodies_nominal()
            .zip(model.bodies_box())
            .map(|(n, b)| BodyParams::<Intervals> {
                mass: centred(b.mass, n.mass),
                com: IVec3::from_f64(n.com),
                inertia: IMat3(std::array::from_fn(|i| std::array::from_fn(|j| centred(b.inertia.0[i][j], n.inertia[i][j])))),
            })
            .collect();
        let fallback = (!com_exact).then(|| (model.interval_params(&Intervals), model.nominal_params(&Intervals)));
        MismatchBound { linear_model, deviation, fallback, full_model: model.clone() }
    }

    /// Upper bounds `ρ_j ≥ |τ_j(x; Δ) − τ_nom,j(x)|` for every state `x` in the
    /// boxes and every `Δ` in the parameter box, including the rounding allowance.
    pub fn rho(&self, q: &[Interval], qd: &[Interval], qd_aux: &[Interval], qdd_aux: &[Interval]) -> Vec<f64> {
        self.rho_and_also(q, qd, qd_aux, qdd_aux, None).0
    }

    /// [`MismatchBound::rho`] and, if asked, the interval RNEA of `also`
    /// (a model with this model's kinematics, e.g. the nominal one) at the
    /// same state, sharing the forward kinematics: each result is bit for
    /// bit what its own RNEA gives.
    pub fn rho_and_also(&self, q: &[Interval], qd: &[Interval], qd_aux: &[Interval], qdd_aux: &[Interval], also: Option<(&Model, &[BodyParams<Intervals>])>) -> (Vec<f64>, Option<Vec<Interval>>) {
        let input = RneaInput { q, qd, qd_aux: Some(qd_aux), qdd: qdd_aux, gravity: true };
        let mut runs: Vec<(&Model, &[BodyParams<Intervals>])> = match &self.fallback {
            None => vec![(&self.linear_model, &self.deviation)],
            Some((full, nominal)) => vec![(&self.full_model, full), (&self.full_model, nominal)],
        };
        let mine = runs.len();
        runs.extend(also);
        let mut out = rnea_shared_kinematics(&Intervals, &runs, &input);
        let extra = (out.len() > mine).then(|| out.pop().expect("the extra run").tau);
        let tau: Vec<Interval> = match &self.fallback {
            None => out.swap_remove(0).tau,
            Some(_) => out[0].tau.iter().zip(&out[1].tau).map(|(x, y)| *x - *y).collect(),
        };
        (tau.iter().map(|t| crate::interval::round::add_up(t.mag(), ROUNDING_ALLOWANCE)).collect(), extra)
    }
}
