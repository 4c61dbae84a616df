//! Certified bounds `σ_m ≤ λ_min(M(q; Δ))` and `σ_M ≥ λ_max(M(q; Δ))` for all
//! `q` within the joint limits and all physically consistent parameters `Δ`
//! in the uncertainty box (MATH §4; the paper's sampled `σ_m` is not a bound).
//!
//! Two sound routes, the better of which is reported:
//! - **Structure.** `M = diag(a) + M_links(q; Δ)` with `M_links` positive
//!   semidefinite for physical parameters, so by Weyl `λ_min(M) ≥ min_j a_j`;
//!   and `λ_max(M) ≤ max_j a_j + tr M_links ≤ max_j a_j + Σ_j Σ_{k ≥ j}
//!   (λ̄(I_k) + m̄_k d̄_jk²)`, with `d̄_jk` a `q`-independent bound on the distance
//!   from joint `j`'s origin to body `k`'s centre of mass (triangle inequality).
//! - **Branch and bound** over
//! boxes of `(q_2 … q_n)` (`M` does not depend on `q_1`): on each box the
//! interval mass matrix `[M] = M_c ± R` gives, by Weyl's inequality,
//! `λ_min ≥ λ_min(M_c) − ‖R‖_∞` and `λ_max ≤ λ_max(M_c) + ‖R‖_∞`; the
//! eigenvalues of the float midpoint `M_c` are verified by interval Cholesky
//! of `M_c − σI` (resp. `τI − M_c`), so floating-point eigen-solvers are only
//! used to guess. Proof: `proofs/eigen_bound.md`.

use crate::dynamics::crba;
use crate::interval::round::{add_up, sub_down};
use crate::interval::Interval;
use crate::model::Model;
use crate::spatial::{Float, Intervals};
use rayon::prelude::*;

/// Parameters of [`certify_eigen_bounds`].
#[derive(Clone, Debug)]
pub struct EigenBoundOptions {
    /// Stop when the certified bound is within this fraction of the best sampled value.
    pub rel_gap: f64,
    /// Stop after evaluating this many boxes.
    pub max_boxes: usize,
    /// Leaves refined per round (in parallel).
    pub batch: usize,
}

impl Default for EigenBoundOptions {
    fn default() -> Self {
        EigenBoundOptions { rel_gap: 0.005, max_boxes: 4_000, batch: 64 }
    }
}

/// The certified bounds and how they were obtained.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct EigenBound {
    pub sigma_m: f64,
    pub sigma_max: f64,
    /// Smallest / largest eigenvalue seen at sampled points (box centres at
    /// the extreme parameter vertices): the certified bounds' reference.
    pub sampled_min: f64,
    pub sampled_max: f64,
    pub boxes: usize,
    pub leaves: usize,
    pub seconds: f64,
    /// The structural bounds alone (see the module documentation).
    pub structural_min: f64,
    pub structural_max: f64,
    /// The branch-and-bound bounds alone.
    pub search_min: f64,
    pub search_max: f64,
}

impl EigenBound {
    /// The robust controller divides by `σ_m` (`ε = √(2 V_M / σ_m)`), so a
    /// model whose bound is not positive cannot be planned for.
    ///
    /// # Errors
    /// `Input` naming the model, the bounds tried and the usual remedy
    /// (a URDF without armature: its wrist inertias alone are tiny and the
    /// search over joint boxes cannot bound them away from zero).
    pub fn require_positive(&self, source: &str) -> crate::error::Result<()> {
        if self.sigma_m > 0.0 && self.sigma_m.is_finite() {
            return Ok(());
        }
        Err(crate::error::Error::input(format!(
            "{source}: no positive lower bound on the mass matrix's eigenvalues could be certified (structural bound, the smallest armature: {}; branch and bound: {:.3e}; smallest sampled eigenvalue: {:.3e}), and the robust controller needs one: give each joint's motor armature (reflected rotor inertia, kg·m²) with --armature a1,..,an or as \"armature\" in the uncertainty file",
            self.structural_min, self.search_min, self.sampled_min
        )))
    }
}

/// The structural bounds `(min_j a_j, max_j a_j + Σ_j bound(M_links,jj))`.
pub fn structural_bounds(model: &Model) -> (f64, f64) {
    use crate::interval::round::mul_up;
    let a_min = model.joints.iter().map(|j| j.armature).fold(f64::INFINITY, f64::min);
    let a_max = model.joints.iter().map(|j| j.armature).fold(f64::NEG_INFINITY, f64::max);
    let norm_up = |v: [f64; 3]| crate::interval::round::sqrt_up(v.iter().fold(0.0, |acc, x| add_up(acc, mul_up(x.abs(), x.abs()))));
    let boxes: Vec<_> = model.bodies_box().collect();
    let n = model.dof();
    // Translation from body k−1's frame origin to body k's (k ≥ 1), and the
    // COM offset of body k, as upper bounds of their lengths.
    let link_len = |k: usize| -> f64 {
        if k < n { norm_up(model.joints[k].origin_translation) } else { norm_up(model.object.as_ref().expect("object").translation) }
    };
    let com_len = |k: usize| -> f64 { norm_up(boxes[k].com.0.map(|x| x.mag())) };
    // λ_max of each body's rotational inertia: Gershgorin with the box's magnitudes.
    let inertia_max = |k: usize| -> f64 {
        let m = &boxes[k].inertia.0;
        (0..3).map(|i| (0..3).fold(0.0, |acc, j| add_up(acc, m[i][j].mag()))).fold(0.0, f64::max)
    };
    let mut trace = 0.0;
    for j in 0..n {
        let mut dist = 0.0; // from origin j to origin k
        for k in j..boxes.len() {
            if k > j {
                dist = add_up(dist, link_len(k));
            }
            let d = add_up(dist, com_len(k));
            trace = add_up(trace, add_up(inertia_max(k), mul_up(boxes[k].mass.hi(), mul_up(d, d))));
        }
    }
    (a_min.max(0.0), add_up(a_max, trace))
}

#[derive(Clone)]
struct Leaf {
    q: Vec<Interval>,
    lower: f64,
    upper: f64,
}

/// Symmetric float matrix from rows.
fn faer_mat(m: &[Vec<f64>]) -> faer::Mat<f64> {
    faer::Mat::from_fn(m.len(), m.len(), |i, j| 0.5 * (m[i][j] + m[j][i]))
}

fn eigen_range(m: &[Vec<f64>]) -> (f64, f64) {
    let ev = faer_mat(m).self_adjoint_eigenvalues(faer::Side::Lower).expect("eigenvalues of a symmetric matrix");
    (ev.iter().cloned().fold(f64::INFINITY, f64::min), ev.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
}

/// Does interval Cholesky succeed on the symmetric interval matrix `a`? If so,
/// every symmetric matrix in `a` is positive definite.
pub fn interval_cholesky_succeeds(a: &[Vec<Interval>]) -> bool {
    let n = a.len();
    let mut l = vec![vec![Interval::ZERO; n]; n];
    for j in 0..n {
        let mut d = a[j][j];
        for k in 0..j {
            d = d - l[j][k].sqr();
        }
        if d.lo() <= 0.0 {
            return false;
        }
        let ljj = d.sqrt().expect("positive");
        l[j][j] = ljj;
        for i in j + 1..n {
            let mut s = a[i][j];
            for k in 0..j {
                s = s - l[i][k] * l[j][k];
            }
            l[i][j] = s / ljj;
        }
    }
    true
}

/// `a − σI` (`min = true`) or `σI − a`, in interval arithmetic.
fn shift(a: &[Vec<Interval>], s: f64, min: bool) -> Vec<Vec<Interval>> {
    let sigma = Interval::point(s);
    a.iter()
        .enumerate()
        .map(|(i, row)| {
            row.iter()
                .enumerate()
                .map(|(j, &x)| match (i == j, min) {
                    (true, true) => x - sigma,
                    (true, false) => sigma - x,
                    (false, true) => x,
                    (false, false) => -x,
                })
                .collect()
        })
        .collect()
}

/// Certified `σ ≤ λ_min(c)` (`min = true`) or `τ ≥ λ_max(c)` for the symmetric
/// float matrix `c`, from an eigen-solver guess verified by interval Cholesky;
/// falls back to Gershgorin's bound (always valid) if verification fails.
fn certified_extreme(c: &[Vec<f64>], guess: f64, min: bool) -> f64 {
    let n = c.len();
    let scale = guess.abs().max(1e-300);
    for rel in [1e-12, 1e-9, 1e-6, 1e-3] {
        let s = if min { guess - rel * scale } else { guess + rel * scale };
        let point: Vec<Vec<Interval>> = c.iter().map(|row| row.iter().map(|&x| Interval::point(x)).collect()).collect();
        let shifted = shift(&point, s, min);
        if interval_cholesky_succeeds(&shifted) {
            return s;
        }
    }
    // Gershgorin: λ ∈ ∪ [c_ii − Σ|c_ij|, c_ii + Σ|c_ij|].
    (0..n)
        .map(|i| {
            let off = (0..n).filter(|&j| j != i).fold(0.0, |acc, j| add_up(acc, c[i][j].abs()));
            if min { sub_down(c[i][i], off) } else { add_up(c[i][i], off) }
        })
        .fold(if min { f64::INFINITY } else { f64::NEG_INFINITY }, |a, b| if min { a.min(b) } else { a.max(b) })
}

/// The largest `σ` (to a relative resolution of 1e-6) for which interval
/// Cholesky proves `[M] − σI` positive definite (`min = true`), or the
/// smallest `τ` proving `τI − [M]` positive definite. Starts from the Weyl
/// bound `λ(M_c) ∓ ‖R‖_∞`, which is always valid, and improves on it.
fn cholesky_bound(m: &[Vec<Interval>], c: &[Vec<f64>], r_inf: f64, guess: f64, min: bool) -> f64 {
    let weyl = if min { sub_down(certified_extreme(c, guess, true), r_inf) } else { add_up(certified_extreme(c, guess, false), r_inf) };
    let proves = |s: f64| interval_cholesky_succeeds(&shift(m, s, min));
    // Bisection between the valid Weyl bound and the midpoint's eigenvalue.
    let (mut ok, mut bad) = (weyl, guess);
    if (min && ok >= bad) || (!min && ok <= bad) {
        return weyl;
    }
    for _ in 0..40 {
        let mid = 0.5 * (ok + bad);
        if proves(mid) {
            ok = mid;
        } else {
            bad = mid;
        }
        if (bad - ok).abs() <= 1e-6 * guess.abs() {
            break;
        }
    }
    ok
}

/// Certified bounds of the eigenvalues of every `M(q; Δ)` with `q` in the box.
fn bound_box(model: &Model, q: &[Interval]) -> (f64, f64) {
    let params = model.interval_params(&Intervals);
    let m = crba(&Intervals, model, &params, q);
    let n = m.len();
    let c: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| m[i][j].mid()).collect()).collect();
    let r_inf = (0..n)
        .map(|i| (0..n).fold(0.0, |acc, j| add_up(acc, m[i][j].rad())))
        .fold(0.0, f64::max);
    let (lo_guess, hi_guess) = eigen_range(&c);
    (cholesky_bound(&m, &c, r_inf, lo_guess, true), cholesky_bound(&m, &c, r_inf, hi_guess, false))
}

/// Eigenvalue range at the box centre for the parameter vertices that make
/// `M` smallest and largest in the Loewner order (all masses and inertias at
/// their lower, resp. upper, ends; `M` is monotone in each).
fn sample_centre(model: &Model, q: &[Interval]) -> (f64, f64) {
    let qc: Vec<f64> = q.iter().map(|x| x.mid()).collect();
    let at = |low: bool| {
        let inertials: Vec<_> = model
            .bodies_box()
            .map(|b| crate::model::Inertial {
                mass: if low { b.mass.lo() } else { b.mass.hi() },
                com: b.com.0.map(|x| x.mid()),
                inertia: b.inertia.0.map(|row| row.map(|x| if x.mid() >= 0.0 { if low { x.lo() } else { x.hi() } } else if low { x.hi() } else { x.lo() })),
            })
            .collect();
        let p = Model::params_from(&Float, &inertials);
        eigen_range(&crba(&Float, model, &p, &qc))
    };
    (at(true).0, at(false).1)
}

fn joint_ranges(model: &Model) -> Vec<Interval> {
    let pi = std::f64::consts::PI;
    model
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            if j == 0 {
                Interval::ZERO // M does not depend on q_1.
            } else {
                let (lo, hi) = joint.position_limit.unwrap_or((-pi - 1e-9, pi + 1e-9));
                Interval::new(lo, hi).expect("validated limits")
            }
        })
        .collect()
}

/// Run the branch and bound.
pub fn certify_eigen_bounds(model: &Model, opts: &EigenBoundOptions) -> EigenBound {
    let start = std::time::Instant::now();
    let eval = |q: Vec<Interval>| -> (Leaf, (f64, f64)) {
        let (lower, upper) = bound_box(model, &q);
        let s = sample_centre(model, &q);
        (Leaf { q, lower, upper }, s)
    };
    let (root, s) = eval(joint_ranges(model));
    let (mut sampled_min, mut sampled_max) = s;
    let mut leaves = vec![root];
    let mut boxes = 1usize;
    let (structural_min, structural_max) = structural_bounds(model);
    loop {
        let sigma_m = leaves.iter().map(|l| l.lower).fold(f64::INFINITY, f64::min).max(structural_min);
        let sigma_max = leaves.iter().map(|l| l.upper).fold(f64::NEG_INFINITY, f64::max).min(structural_max);
        let gap_min = (sampled_min - sigma_m) / sampled_min.abs();
        let gap_max = (sigma_max - sampled_max) / sampled_max.abs();
        if (gap_min <= opts.rel_gap && gap_max <= opts.rel_gap) || boxes >= opts.max_boxes {
            break;
        }
        // Refine the leaves that limit either bound.
        // Refine only the side whose gap is still open, and there only the
        // leaves that keep it open.
        let thr_min = sampled_min - opts.rel_gap * sampled_min.abs();
        let thr_max = sampled_max + opts.rel_gap * sampled_max.abs();
        let (open_min, open_max) = (gap_min > opts.rel_gap, gap_max > opts.rel_gap);
        leaves.sort_by(|a, b| a.lower.total_cmp(&b.lower));
        let mut chosen = Vec::new();
        let mut rest = Vec::new();
        for l in leaves.drain(..) {
            if chosen.len() < opts.batch && ((open_min && l.lower < thr_min) || (open_max && l.upper > thr_max)) {
                chosen.push(l);
            } else {
                rest.push(l);
            }
        }
        if chosen.is_empty() {
            leaves = rest;
            break;
        }
        let children: Vec<Vec<Interval>> = chosen
            .iter()
            .flat_map(|l| {
                // Bisect the widest joint range (q_1 never: it is a point).
                let (d, _) = l.q.iter().enumerate().map(|(i, x)| (i, x.width())).max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
                let m = l.q[d].mid();
                let mut a = l.q.clone();
                let mut b = l.q.clone();
                a[d] = Interval::new(l.q[d].lo(), m).unwrap();
                b[d] = Interval::new(m, l.q[d].hi()).unwrap();
                [a, b]
            })
            .collect();
        boxes += children.len();
        let evaluated: Vec<(Leaf, (f64, f64))> = children.into_par_iter().map(eval).collect();
        for (leaf, (smin, smax)) in evaluated {
            sampled_min = sampled_min.min(smin);
            sampled_max = sampled_max.max(smax);
            rest.push(leaf);
        }
        leaves = rest;
    }
    let search_min = leaves.iter().map(|l| l.lower).fold(f64::INFINITY, f64::min);
    let search_max = leaves.iter().map(|l| l.upper).fold(f64::NEG_INFINITY, f64::max);
    EigenBound {
        sigma_m: search_min.max(structural_min),
        sigma_max: search_max.min(structural_max),
        structural_min,
        structural_max,
        search_min,
        search_max,
        sampled_min,
        sampled_max,
        boxes,
        leaves: leaves.len(),
        seconds: start.elapsed().as_secs_f64(),
    }
}
