//! PZ enclosures of a plan's desired position, velocity and acceleration over
//! time interval `T_i = [i Δt, (i+1) Δt]` (0-based), for every `k ∈ [−1, 1]^n`
//! at once: `s = t/t_f` becomes `s_mid + s_rad x_t` with the time
//! indeterminate of interval `i`, and each joint keeps `k_j` as an
//! indeterminate, so the optimiser can slice the result at any `k`.
//! Sound by the PZ operations it uses (proofs/trajectory_enclosure.md).

use super::plan::{DesiredState, PlanSettings, A, B, C};
use crate::interval::Interval;
use crate::pz::{IndetId, Pz};

/// Enclosures over one time interval.
#[derive(Clone, Debug)]
pub struct TrajectoryEnclosure {
    /// The time interval (s).
    pub t: Interval,
    pub q: Vec<Pz<1>>,
    pub qd: Vec<Pz<1>>,
    pub qdd: Vec<Pz<1>>,
}

fn derivative(c: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|m| if m < 5 { (m + 1) as f64 * c[m + 1] } else { 0.0 })
}

/// `Σ c_m s^m` from the powers of `s` (small exact coefficients).
fn poly(c: &[f64; 6], powers: &[Pz<1>]) -> Pz<1> {
    let mut out = Pz::scalar(0.0);
    for (m, p) in powers.iter().enumerate() {
        if c[m] != 0.0 {
            out = out.add(&p.scale(c[m]));
        }
    }
    out
}

fn iv(x: f64) -> Interval {
    Interval::point(x)
}

/// Enclose `q_d, q̇_d, q̈_d` over `T_i` for all `k`.
///
/// # Panics
/// If `i ≥ settings.n_t` or lengths disagree.
#[track_caller]
pub fn enclose_interval(start: &DesiredState, settings: &PlanSettings, i: usize) -> TrajectoryEnclosure {
    assert!(i < settings.n_t, "enclose_interval: interval {i} of {}", settings.n_t);
    enclose_span(start, settings, i, i + 1)
}

/// The normalised times `s = t/t_f` of intervals `first..end`: the union
/// `[first, end]/n_t`, rounded outward. Its float midpoint and radius are the
/// `s_mid`, `s_rad` of the enclosure's `s = s_mid + s_rad x_t`.
pub fn span_times(settings: &PlanSettings, first: usize, end: usize) -> Interval {
    Interval::new(first as f64, end as f64).expect("first <= end") / iv(settings.n_t as f64)
}

/// [`enclose_interval`] over the union of the intervals `first..end`, with the
/// time indeterminate of interval `first` (so `enclose_span(i, i + 1)` is
/// `enclose_interval(i)`, float for float).
///
/// # Panics
/// If `first >= end`, `end > settings.n_t` or lengths disagree.
#[track_caller]
pub fn enclose_span(start: &DesiredState, settings: &PlanSettings, first: usize, end: usize) -> TrajectoryEnclosure {
    assert!(first < end && end <= settings.n_t, "enclose_span: intervals {first}..{end} of {}", settings.n_t);
    let s_iv = span_times(settings, first, end);
    let s = Pz::scalar_linear(s_iv.mid(), s_iv.rad(), IndetId::time(first));
    let n = start.q.len();
    let mut powers = vec![Pz::scalar(1.0)];
    for m in 1..6 {
        let next = powers[m - 1].mul(&s);
        powers.push(next);
    }
    let (a, b, c) = (poly(&A, &powers), poly(&B, &powers), poly(&C, &powers));
    let (da, db, dc) = (derivative(&A), derivative(&B), derivative(&C));
    let (pa, pb, pc) = (poly(&da, &powers), poly(&db, &powers), poly(&dc, &powers));
    let (dda, ddb, ddc) = (derivative(&da), derivative(&db), derivative(&dc));
    let (ppa, ppb, ppc) = (poly(&dda, &powers), poly(&ddb, &powers), poly(&ddc, &powers));
    let tf = iv(settings.t_f);
    let (mut q, mut qd, mut qdd) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for j in 0..n {
        let (v0, a0) = (iv(start.qd[j]), iv(start.qdd[j]));
        let k = Pz::scalar_linear(0.0, 1.0, IndetId::k(j));
        let eta = iv(settings.eta[j]);
        let qj = a.scale_interval(v0 * tf).add(&b.scale_interval(a0 * tf * tf)).add(&c.mul(&k).scale_interval(eta)).add_const([start.q[j]]);
        let qdj = pa.scale_interval(v0).add(&pb.scale_interval(a0 * tf)).add(&pc.mul(&k).scale_interval(eta / tf));
        let qddj = ppa.scale_interval(v0 / tf).add(&ppb.scale_interval(a0)).add(&ppc.mul(&k).scale_interval(eta / (tf * tf)));
        q.push(qj);
        qd.push(qdj);
        qdd.push(qddj);
    }
    TrajectoryEnclosure { t: s_iv * tf, q, qd, qdd }
}
