//! A plan evaluated over an interval of time in plain interval arithmetic:
//! enclosures of `q_d`, `q̇_d`, `q̈_d` for every `t` in `[t_lo, t_hi]`, for
//! the one `k` of the plan. This is the independent verifier's route to the
//! desired motion (no polynomial zonotopes).
//!
//! Per joint the plan is one quintic in `s = t / t_f`,
//! `P(s) = Σ_m p_m s^m` with `p_m = q0 δ_m0 + q̇0 t_f A_m + q̈0 t_f² B_m + η k C_m`
//! (the coefficients enclosed in intervals), and `q̇_d = P'(s)/t_f`,
//! `q̈_d = P''(s)/t_f²`. Each polynomial is enclosed twice over `S` and the
//! two enclosures are intersected: Horner's scheme over `S`, and the mean-value
//! form `P(m) + P'(S)(S − m)` (tighter on narrow `S`). Both contain the exact
//! range because every operation rounds outward. Proof:
//! `proofs/certificate_verifier.md`.

use super::plan::{Plan, A, B, C};
use crate::interval::Interval;

/// Enclosures of the desired motion over one time interval.
#[derive(Clone, Debug)]
pub struct PlanEnclosure {
    pub q: Vec<Interval>,
    pub qd: Vec<Interval>,
    pub qdd: Vec<Interval>,
}

impl PlanEnclosure {
    /// The degenerate enclosure of given desired signals.
    pub fn points(q: &[f64], qd: &[f64], qdd: &[f64]) -> Self {
        let pt = |v: &[f64]| v.iter().map(|&x| Interval::point(x)).collect();
        PlanEnclosure { q: pt(q), qd: pt(qd), qdd: pt(qdd) }
    }
}

fn horner(c: &[Interval], s: Interval) -> Interval {
    c.iter().rev().fold(Interval::ZERO, |acc, &x| acc * s + x)
}

fn derivative(c: &[Interval]) -> Vec<Interval> {
    (1..c.len()).map(|m| c[m] * Interval::point(m as f64)).collect()
}

/// Enclosure of `{P(s) : s ∈ S}`: Horner ∩ mean-value form.
fn range(c: &[Interval], dc: &[Interval], s: Interval) -> Interval {
    let h = horner(c, s);
    if dc.is_empty() || !s.is_bounded() {
        return h;
    }
    let m = s.mid();
    let mv = horner(c, Interval::point(m)) + horner(dc, s) * (s - Interval::point(m));
    // Both contain the range, so they intersect; fall back to Horner if
    // rounding ever made them disjoint (it cannot, but stay total).
    h.intersection(mv).unwrap_or(h)
}

/// Interval coefficients of joint `j`'s quintic in `s`.
fn coefficients(plan: &Plan, j: usize) -> Vec<Interval> {
    let tf = Interval::point(plan.t_f);
    let v0 = Interval::point(plan.start.qd[j]) * tf;
    let a0 = Interval::point(plan.start.qdd[j]) * tf * tf;
    let ek = Interval::point(plan.eta[j]) * Interval::point(plan.k[j]);
    (0..6)
        .map(|m| {
            let base = if m == 0 { Interval::point(plan.start.q[j]) } else { Interval::ZERO };
            base + v0 * Interval::point(A[m]) + a0 * Interval::point(B[m]) + ek * Interval::point(C[m])
        })
        .collect()
}

/// Enclose the plan's desired motion for every `s = t / t_f ∈ s_range`
/// (`s_range ⊆ [0, 1]`; outside it `Plan::eval` clamps and this does not).
///
/// # Panics
/// If `s_range` is not inside `[0, 1]`.
#[track_caller]
pub fn enclose_plan_interval(plan: &Plan, s_range: Interval) -> PlanEnclosure {
    assert!(s_range.lo() >= 0.0 && s_range.hi() <= 1.0, "enclose_plan_interval: s = {s_range} must lie in [0, 1]");
    let n = plan.dof();
    let tf = Interval::point(plan.t_f);
    let tf2 = tf * tf;
    let mut out = PlanEnclosure { q: Vec::with_capacity(n), qd: Vec::with_capacity(n), qdd: Vec::with_capacity(n) };
    for j in 0..n {
        let p = coefficients(plan, j);
        let dp = derivative(&p);
        let ddp = derivative(&dp);
        let dddp = derivative(&ddp);
        out.q.push(range(&p, &dp, s_range));
        out.qd.push(range(&dp, &ddp, s_range) / tf);
        out.qdd.push(range(&ddp, &dddp, s_range) / tf2);
    }
    out
}

/// A plan's polynomials with interval coefficients, formed once, to enclose
/// its exact desired motion at many single times (the simulator's step
/// starts): Horner's scheme over the enclosed `s`, which contains the exact
/// value at every `s` of the interval (every operation rounds outward). On a
/// thin `s` the mean-value form of [`enclose_plan_interval`] adds nothing.
#[derive(Clone, Debug)]
pub struct ExactPlan {
    p: Vec<[Interval; 6]>,
    dp: Vec<[Interval; 5]>,
    ddp: Vec<[Interval; 4]>,
    tf: Interval,
    tf2: Interval,
}

impl ExactPlan {
    pub fn new(plan: &Plan) -> Self {
        let (mut p, mut dp, mut ddp) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..plan.dof() {
            let c = coefficients(plan, j);
            let d = derivative(&c);
            let dd = derivative(&d);
            p.push(std::array::from_fn(|m| c[m]));
            dp.push(std::array::from_fn(|m| d[m]));
            ddp.push(std::array::from_fn(|m| dd[m]));
        }
        let tf = Interval::point(plan.t_f);
        ExactPlan { p, dp, ddp, tf, tf2: tf * tf }
    }

    /// Enclosures of the exact desired motion at every time of
    /// `t ∩ [0, ∞)` (plan-local times are never negative; an enclosure
    /// computed outward may reach below 0): `s = t / t_f` enclosed and
    /// clamped to `[0, 1]`, since after `t_f` the plan rests at its end
    /// (where its exact velocity and acceleration are zero, as at `s = 1`).
    ///
    /// # Panics
    /// If `t` lies wholly below `0` or is unbounded.
    #[track_caller]
    pub fn at(&self, t: Interval) -> PlanEnclosure {
        assert!(t.hi() >= 0.0 && t.is_bounded(), "ExactPlan::at: t = {t} must be a bounded time >= 0");
        let s = t / self.tf;
        let s = Interval::new(s.lo().clamp(0.0, 1.0), s.hi().clamp(0.0, 1.0)).expect("ordered ends");
        PlanEnclosure {
            q: self.p.iter().map(|c| horner(c, s)).collect(),
            qd: self.dp.iter().map(|c| horner(c, s) / self.tf).collect(),
            qdd: self.ddp.iter().map(|c| horner(c, s) / self.tf2).collect(),
        }
    }
}
