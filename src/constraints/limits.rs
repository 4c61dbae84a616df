//! Joint-position, joint-velocity and input-torque limit constraints (MATH §7)
//! per time interval, as `value(k) ≤ 0` with gradients, from the reachable
//! sets: position `q_d(T_i; k) ⊕ ε_p` within `[q_min, q_max]` (continuous
//! joints have none), velocity `|q̇_d(T_i; k)| + ε_v ≤ q̇_max`, input
//! `|τ_nom(T_i; k)| + input_radius ≤ τ_max`. The joint-state PZs of the reach
//! sets already contain the tracking error, so their `P(k) ± R` split bounds
//! the executed motion. Proof: `proofs/limit_constraints.md`.

use super::contact::Component;
use crate::interval::Interval;
use crate::model::Model;
use crate::reach::IntervalReach;

/// What a limit constraint limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    PositionUpper,
    PositionLower,
    Velocity,
    Torque,
}

/// One constraint `sign · P(k) + R + offset ≤ 0` (with `|P|` for magnitude limits).
#[derive(Clone, Debug)]
pub struct LimitConstraint {
    pub interval: usize,
    pub joint: usize,
    pub kind: LimitKind,
    pub comp: Component,
    /// Added to the bound: `−limit` plus any extra radius (input bound).
    pub offset: f64,
}

impl LimitConstraint {
    /// Value and gradient at `k` (floating point).
    pub fn eval(&self, k: &[f64], grad: &mut [f64]) -> f64 {
        self.eval_pw(&crate::constraints::PowTable::new(k), Some(grad))
    }

    /// [`LimitConstraint::eval`] at the `k` of a power table shared by every
    /// constraint evaluated there (the same floats); the gradient only if asked.
    pub fn eval_pw(&self, pw: &crate::constraints::PowTable, grad: Option<&mut [f64]>) -> f64 {
        let (p, mut grad) = match grad {
            Some(g) => (self.comp.poly.eval_grad_pw(pw, g), Some(g)),
            None => (self.comp.poly.eval_pw(pw), None),
        };
        let r = self.comp.radius + self.offset;
        let (value, sign) = match self.kind {
            LimitKind::PositionUpper => (p + r, None),
            LimitKind::PositionLower => (-p + r, Some(-1.0)),
            LimitKind::Velocity | LimitKind::Torque => (p.abs() + r, Some(p.signum())),
        };
        if let (Some(s), Some(g)) = (sign, grad.as_deref_mut()) {
            g.iter_mut().for_each(|x| *x *= s);
        }
        value
    }

    /// Rigorous upper bound at `k`.
    pub fn sound_upper(&self, k: &[f64]) -> f64 {
        self.upper_from(self.comp.poly.eval_interval(k))
    }

    /// Rigorous upper bound over every `k` of `[−1, 1]^n` at once.
    pub fn upper_over_all_k(&self) -> f64 {
        self.upper_from(self.comp.poly.range())
    }

    fn upper_from(&self, p: Interval) -> f64 {
        let r = Interval::point(self.comp.radius) + Interval::point(self.offset);
        let v = match self.kind {
            LimitKind::PositionUpper => p + r,
            LimitKind::PositionLower => -p + r,
            LimitKind::Velocity | LimitKind::Torque => Interval::point(p.mag()) + r,
        };
        v.hi()
    }
}

/// All limit constraints of one interval's reachable sets.
pub fn limit_constraints(model: &Model, r: &IntervalReach) -> Vec<LimitConstraint> {
    let n = model.dof();
    let mut out = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        let q = Component::from_pz(&r.q[j], 0, n);
        if let Some((lo, hi)) = joint.position_limit {
            out.push(LimitConstraint { interval: r.index, joint: j, kind: LimitKind::PositionUpper, comp: q.clone(), offset: (-Interval::point(hi)).hi() });
            out.push(LimitConstraint { interval: r.index, joint: j, kind: LimitKind::PositionLower, comp: q, offset: Interval::point(lo).hi() });
        }
        let qd = Component::from_pz(&r.qd[j], 0, n);
        out.push(LimitConstraint { interval: r.index, joint: j, kind: LimitKind::Velocity, comp: qd, offset: -joint.velocity_limit });
        if let Some(input) = &r.input {
            let tau = Component::from_pz(&input[j], 0, n);
            let offset = (Interval::point(r.input_radius) - Interval::point(joint.torque_limit)).hi();
            out.push(LimitConstraint { interval: r.index, joint: j, kind: LimitKind::Torque, comp: tau, offset });
        }
    }
    out
}
