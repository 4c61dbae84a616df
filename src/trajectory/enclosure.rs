//! PZ enclosures of a plan's desired position, velocity and acceleration over
//! time interval `T_i = [i Δt, (i+1) Δt]` (0-based), for every `k ∈ [−1, 1]^n`
//! at once: `s = t/t_f` becomes `s_mid + s_rad x_t` with the time
//! indeterminate of interval `i`, and each joint keeps `k_j` as an
//! indeterminate, so the optimiser can slice the result at any `k`.
//! The coefficients of each polynomial in `x_t` and `k_j` are enclosed in
//! interval arithmetic and stored as a PZ (proofs/trajectory_enclosure.md).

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

/// The coefficients of `P(s_mid + s_rad x)` in powers of `x`, as intervals
/// that contain the exact ones: Horner's scheme on polynomials in `x`,
/// `Q ← Q·(s_mid + s_rad x) + p_m`, in interval arithmetic.
fn in_powers_of_x(p: &[f64; 6], s_mid: f64, s_rad: f64) -> [Interval; 6] {
    let (c, d) = (iv(s_mid), iv(s_rad));
    let mut q = [Interval::ZERO; 6];
    for m in (0..6).rev() {
        // Before this step the exact `Q` has degree at most 4 − m, so its
        // `x⁵` coefficient is 0 and the `x⁶` term this step would form is 0:
        // leaving it out is exact. (The stored interval holds that 0 but is
        // not exactly `[0, 0]`: sums of zeros step outward.)
        debug_assert!(q[5].contains(0.0));
        let mut next: [Interval; 6] = std::array::from_fn(|e| if e > 0 { q[e] * c + q[e - 1] * d } else { q[0] * c });
        next[0] = next[0] + iv(p[m]);
        q = next;
    }
    q
}

/// `offset + f₀ a(x) + f₁ b(x) + f₂ k c(x)` for the polynomials `a, b, c` in
/// powers of `x` (the time indeterminate) and the factor intervals `f`:
/// one interval per coefficient of `x^m` and of `k x^m`, stored as a PZ by
/// [`Pz::from_interval_poly2`].
fn joint_pz(polys: [&[Interval; 6]; 3], f: [Interval; 3], offset: f64, time: IndetId, k: IndetId) -> Pz<1> {
    let [a, b, c] = polys;
    let mut coeffs: [[Interval; 2]; 6] = std::array::from_fn(|m| [f[0] * a[m] + f[1] * b[m], f[2] * c[m]]);
    // Directed additions step outward even when a term is zero: add only a
    // non-zero offset.
    if offset != 0.0 {
        coeffs[0][0] = coeffs[0][0] + iv(offset);
    }
    // A coefficient that overflowed (a huge start state) leaves the whole
    // line, as the PZ operations' `sanitize` would.
    Pz::from_interval_poly2(time, k, &coeffs).unwrap_or_else(|_| Pz::from_terms([0.0], &Vec::<(Vec<(IndetId, u8)>, [f64; 1])>::new(), [f64::INFINITY]).expect("an infinite remainder is valid"))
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
    let span = Span::new(start, settings, first, end);
    let (da, db, dc) = (derivative(&A), derivative(&B), derivative(&C));
    let (dda, ddb, ddc) = (derivative(&da), derivative(&db), derivative(&dc));
    let (pa, pb, pc) = (span.x(&da), span.x(&db), span.x(&dc));
    let (ppa, ppb, ppc) = (span.x(&dda), span.x(&ddb), span.x(&ddc));
    let tf = iv(settings.t_f);
    let (mut qd, mut qdd) = (Vec::with_capacity(span.n), Vec::with_capacity(span.n));
    for j in 0..span.n {
        let (v0, a0, eta, k) = (iv(start.qd[j]), iv(start.qdd[j]), iv(settings.eta[j]), IndetId::k(j));
        qd.push(joint_pz([&pa, &pb, &pc], [v0, a0 * tf, eta / tf], 0.0, span.time, k));
        qdd.push(joint_pz([&ppa, &ppb, &ppc], [v0 / tf, a0, eta / (tf * tf)], 0.0, span.time, k));
    }
    TrajectoryEnclosure { t: span.times * tf, q: span.positions(start, settings), qd, qdd }
}

/// The `q` of [`enclose_span`] alone, the same floats (what the forward
/// occupancy needs of the plan).
///
/// # Panics
/// As [`enclose_span`].
#[track_caller]
pub fn enclose_span_positions(start: &DesiredState, settings: &PlanSettings, first: usize, end: usize) -> Vec<Pz<1>> {
    Span::new(start, settings, first, end).positions(start, settings)
}

/// The time of intervals `first..end` as `s = s_mid + s_rad x_t`.
struct Span {
    times: Interval,
    s_mid: f64,
    s_rad: f64,
    time: IndetId,
    n: usize,
}

impl Span {
    #[track_caller]
    fn new(start: &DesiredState, settings: &PlanSettings, first: usize, end: usize) -> Span {
        assert!(first < end && end <= settings.n_t, "enclose_span: intervals {first}..{end} of {}", settings.n_t);
        let times = span_times(settings, first, end);
        Span { times, s_mid: times.mid(), s_rad: times.rad(), time: IndetId::time(first), n: start.q.len() }
    }

    fn x(&self, p: &[f64; 6]) -> [Interval; 6] {
        in_powers_of_x(p, self.s_mid, self.s_rad)
    }

    fn positions(&self, start: &DesiredState, settings: &PlanSettings) -> Vec<Pz<1>> {
        let (a, b, c) = (self.x(&A), self.x(&B), self.x(&C));
        let tf = iv(settings.t_f);
        (0..self.n)
            .map(|j| {
                let (v0, a0, eta) = (iv(start.qd[j]), iv(start.qdd[j]), iv(settings.eta[j]));
                joint_pz([&a, &b, &c], [v0 * tf, a0 * tf * tf, eta], start.q[j], self.time, IndetId::k(j))
            })
            .collect()
    }
}
