//! Extrema of a plan's position and velocity over `[0, t_f]`, with their
//! gradients in `k` (for joint and velocity limits in the optimiser).
//!
//! Position and velocity are polynomials of degree 5 and 4 in `s`; their
//! extrema are at `s ∈ {0, 1}` or at real roots of the derivative in `(0, 1)`,
//! found by isolating roots recursively through the derivatives (each root of
//! `p'` bounds an interval where `p` is monotone, searched by bisection).
//! The gradient follows from the envelope theorem: `∂/∂k max_s q = η c(s*)`.
//! These are values for optimisation; the sound joint-limit check of a plan
//! uses the interval enclosures (`trajectory::enclosure`).

use super::plan::{poly3, Plan, A, B, C};

/// Real roots in `(lo, hi)` of the polynomial with coefficients `p` (power basis).
fn roots_in(p: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    let deg = p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    if deg == 0 {
        return Vec::new();
    }
    let eval = |x: f64| p[..=deg].iter().rev().fold(0.0, |acc, &c| acc * x + c);
    let dp: Vec<f64> = (1..=deg).map(|m| m as f64 * p[m]).collect();
    let mut cuts = vec![lo];
    cuts.extend(roots_in(&dp, lo, hi));
    cuts.push(hi);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        let (mut a, mut b) = (w[0], w[1]);
        let (fa, fb) = (eval(a), eval(b));
        if fa == 0.0 && a > lo {
            out.push(a);
            continue;
        }
        if fa * fb > 0.0 || a == b {
            continue;
        }
        let sa = fa.signum();
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if eval(m).signum() == sa {
                a = m;
            } else {
                b = m;
            }
        }
        let r = 0.5 * (a + b);
        if r > lo && r < hi {
            out.push(r);
        }
    }
    out.dedup();
    out
}

/// Extremum of one joint's quantity over the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    pub value: f64,
    /// Time at which it is attained.
    pub t: f64,
    /// `∂ value / ∂ k_j`.
    pub dk: f64,
}

/// `(min, max)` of `q_d,j(t)` over `[0, t_f]`.
pub fn position_extrema(plan: &Plan, j: usize) -> (Extremum, Extremum) {
    let tf = plan.t_f;
    let (v0, a0, ek, eta) = (plan.start.qd[j], plan.start.qdd[j], plan.eta[j] * plan.k[j], plan.eta[j]);
    let coeff: Vec<f64> = (0..6).map(|m| v0 * tf * A[m] + a0 * tf * tf * B[m] + ek * C[m]).collect();
    let deriv: Vec<f64> = (1..6).map(|m| m as f64 * coeff[m]).collect();
    let mut cands = vec![0.0, 1.0];
    cands.extend(roots_in(&deriv, 0.0, 1.0));
    let at = |s: f64| {
        let q = plan.start.q[j] + v0 * tf * poly3(&A, s).0 + a0 * tf * tf * poly3(&B, s).0 + ek * poly3(&C, s).0;
        Extremum { value: q, t: s * tf, dk: eta * poly3(&C, s).0 }
    };
    pick(cands.into_iter().map(at))
}

/// `(min, max)` of `q̇_d,j(t)` over `[0, t_f]`.
pub fn velocity_extrema(plan: &Plan, j: usize) -> (Extremum, Extremum) {
    let tf = plan.t_f;
    let (v0, a0, ek, eta) = (plan.start.qd[j], plan.start.qdd[j], plan.eta[j] * plan.k[j], plan.eta[j]);
    // q̇ = Σ m p_m s^(m−1), p_m = v0 tf A_m + a0 tf² B_m + ek C_m, divided by tf.
    let p: Vec<f64> = (0..6).map(|m| v0 * tf * A[m] + a0 * tf * tf * B[m] + ek * C[m]).collect();
    let vel: Vec<f64> = (1..6).map(|m| m as f64 * p[m] / tf).collect();
    let dvel: Vec<f64> = (1..5).map(|m| m as f64 * vel[m]).collect();
    let mut cands = vec![0.0, 1.0];
    cands.extend(roots_in(&dvel, 0.0, 1.0));
    let at = |s: f64| {
        let v = vel.iter().rev().fold(0.0, |acc, &c| acc * s + c);
        Extremum { value: v, t: s * tf, dk: eta * poly3(&C, s).1 / tf }
    };
    pick(cands.into_iter().map(at))
}

fn pick(it: impl Iterator<Item = Extremum>) -> (Extremum, Extremum) {
    let all: Vec<Extremum> = it.collect();
    let min = *all.iter().min_by(|a, b| a.value.total_cmp(&b.value)).unwrap();
    let max = *all.iter().max_by(|a, b| a.value.total_cmp(&b.value)).unwrap();
    (min, max)
}
