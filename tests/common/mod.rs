//! Shared machinery of the soundness suites: exact arithmetic, random PZs,
//! samples of the indeterminate box, exact evaluation, and sample counters.

#![allow(dead_code)]

pub mod exact;

use exact::{within, Dy};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use waitr::pz::{IndetId, IndetKind, Pz};

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Counts checked samples and escapes; a suite that checked nothing fails.
pub struct Tally {
    name: &'static str,
    samples: AtomicUsize,
    escapes: AtomicUsize,
}

impl Tally {
    pub const fn new(name: &'static str) -> Self {
        Tally { name, samples: AtomicUsize::new(0), escapes: AtomicUsize::new(0) }
    }

    pub fn check(&self, ok: bool) -> bool {
        self.samples.fetch_add(1, Ordering::Relaxed);
        if !ok {
            self.escapes.fetch_add(1, Ordering::Relaxed);
        }
        ok
    }

    pub fn samples(&self) -> usize {
        self.samples.load(Ordering::Relaxed)
    }

    /// Print the count and fail unless at least `min` samples were checked
    /// and none escaped.
    pub fn finish(&self, min: usize) {
        let (s, e) = (self.samples(), self.escapes.load(Ordering::Relaxed));
        // Written to stderr directly so that `cargo test` shows the count
        // without --nocapture (the harness captures only print! macros).
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "soundness {}: {s} samples checked, {e} escapes", self.name);
        assert_eq!(e, 0, "{}: {e} of {s} samples escaped the enclosure", self.name);
        assert!(s >= min, "{}: only {s} samples checked (need {min})", self.name);
    }
}

/// A float of random sign with a magnitude spread over many orders, with
/// occasional zeros, tiny and huge values.
pub fn wild(r: &mut impl Rng) -> f64 {
    let sign = if r.gen_bool(0.5) { -1.0 } else { 1.0 };
    let mant: f64 = r.gen_range(0.5..2.0);
    let exp: i32 = match r.gen_range(0..100) {
        0..=4 => return 0.0,
        5..=7 => r.gen_range(-300..-200),
        8..=10 => r.gen_range(80..120),
        11..=14 => r.gen_range(-40..-13),
        _ => r.gen_range(-6..7),
    };
    sign * mant * 10f64.powi(exp)
}

/// A moderate float (for arguments of sin/cos and for well-scaled PZs).
pub fn moderate(r: &mut impl Rng, scale: f64) -> f64 {
    match r.gen_range(0..20) {
        0 => 0.0,
        1 => scale,
        2 => -scale,
        _ => r.gen_range(-scale..scale),
    }
}

/// The pool of indeterminates random PZs draw from: more than 8, so that
/// exponent rows span two words, and of several kinds.
pub fn pool() -> Vec<IndetId> {
    let mut v: Vec<IndetId> = (0..4).map(IndetId::k).collect();
    v.push(IndetId::tracking_pos(0));
    v.push(IndetId::tracking_vel(1));
    v.push(IndetId::time(3));
    v.extend((0..4).map(|i| IndetId::new(IndetKind::Fresh, i)));
    v.push(IndetId::new(IndetKind::Taylor, 9));
    v
}

#[derive(Clone, Copy)]
pub struct GenOpts {
    pub max_monomials: usize,
    pub max_exponent: u8,
    /// Coefficient magnitudes: wild (tiny/huge) or moderate with this scale.
    pub wild: bool,
    pub scale: f64,
    /// How many indeterminates of the pool may be used (prefix).
    pub vars: usize,
}

impl Default for GenOpts {
    fn default() -> Self {
        GenOpts { max_monomials: 10, max_exponent: 4, wild: true, scale: 1.0, vars: 11 }
    }
}

/// A random PZ in `R^N`: shared indeterminates with other PZs of the same
/// pool, zero and all-even exponents, zero and non-zero remainders.
pub fn random_pz<const N: usize>(r: &mut impl Rng, o: GenOpts) -> Pz<N> {
    let pool = pool();
    let val = |r: &mut ChaCha8Rng| if o.wild { wild(r) } else { moderate(r, o.scale) };
    let mut rr = ChaCha8Rng::seed_from_u64(r.gen());
    let center: [f64; N] = std::array::from_fn(|_| val(&mut rr));
    let m = rr.gen_range(0..=o.max_monomials);
    let mut terms = Vec::new();
    for _ in 0..m {
        let nv = rr.gen_range(1..=3usize.min(o.vars));
        let even = rr.gen_bool(0.3);
        let mut mono: Vec<(IndetId, u8)> = Vec::new();
        while mono.len() < nv {
            let v = pool[rr.gen_range(0..o.vars)];
            if mono.iter().any(|(u, _)| *u == v) {
                continue;
            }
            let mut e = rr.gen_range(1..=o.max_exponent);
            if even {
                e = (e + 1) / 2 * 2;
            }
            mono.push((v, e.min(o.max_exponent)));
        }
        let g: [f64; N] = std::array::from_fn(|_| val(&mut rr));
        terms.push((mono, g));
    }
    let rem: [f64; N] = std::array::from_fn(|_| if rr.gen_bool(0.4) { 0.0 } else { val(&mut rr).abs() });
    Pz::from_terms(center, &terms, rem).expect("generator makes valid PZs")
}

/// A point of the indeterminate box: random, with vertices and zeros mixed in.
pub fn random_point(r: &mut impl Rng) -> HashMap<IndetId, f64> {
    let vertex = r.gen_bool(0.25);
    pool()
        .into_iter()
        .map(|v| {
            let x = if vertex {
                if r.gen_bool(0.5) { 1.0 } else { -1.0 }
            } else {
                match r.gen_range(0..10) {
                    0 => 0.0,
                    1 => 1.0,
                    2 => -1.0,
                    _ => r.gen_range(-1.0..=1.0),
                }
            };
            (v, x)
        })
        .collect()
}

/// A point of the remainder box `[-r, r]` (ends included).
pub fn random_rem<const N: usize>(r: &mut impl Rng, rem: [f64; N]) -> [f64; N] {
    rem.map(|b| {
        if b == 0.0 || !b.is_finite() {
            return 0.0;
        }
        match r.gen_range(0..5) {
            0 => b,
            1 => -b,
            _ => b * r.gen_range(-1.0..=1.0),
        }
    })
}

/// Exact value of the polynomial part (centre + monomials) at `x`.
pub fn eval_poly<const N: usize>(p: &Pz<N>, x: &HashMap<IndetId, f64>) -> [Dy; N] {
    eval_poly_exact(p, &x.iter().map(|(v, s)| (*v, Dy::from_f64(*s))).collect())
}

/// [`eval_poly`] at a point given exactly (e.g. an affine image of a float point).
pub fn eval_poly_exact<const N: usize>(p: &Pz<N>, x: &HashMap<IndetId, Dy>) -> [Dy; N] {
    let mut out: [Dy; N] = std::array::from_fn(|k| Dy::from_f64(p.center()[k]));
    for i in 0..p.len() {
        let m = p.monomial(i).into_iter().fold(Dy::from_int(1), |m, (v, e)| m.mul(&x[&v].powi(e as u32)));
        let g = p.coeff(i);
        for k in 0..N {
            out[k] = out[k].add(&Dy::from_f64(g[k]).mul(&m));
        }
    }
    out
}

/// Exact value of one point of the set: polynomial part plus a remainder point.
pub fn eval_point<const N: usize>(p: &Pz<N>, x: &HashMap<IndetId, f64>, e: &[f64; N]) -> [Dy; N] {
    let poly = eval_poly(p, x);
    std::array::from_fn(|k| poly[k].add(&Dy::from_f64(e[k])))
}

/// Does `out` contain the exact value `v` at the indeterminate point `x`?
/// (The remainder of `out` is independent, so: `|v − out_poly(x)| ≤ rem`.)
pub fn contains_at<const N: usize>(out: &Pz<N>, x: &HashMap<IndetId, f64>, v: &[Dy; N]) -> bool {
    let poly = eval_poly(out, x);
    (0..N).all(|k| within(&v[k].sub(&poly[k]), out.remainder()[k]))
}

/// Exact bilinear maps matching the crate's coefficient products.
pub fn exact_matvec(m: &[Dy; 9], v: &[Dy; 3]) -> [Dy; 3] {
    std::array::from_fn(|i| m[3 * i].mul(&v[0]).add(&m[3 * i + 1].mul(&v[1])).add(&m[3 * i + 2].mul(&v[2])))
}

pub fn exact_matmat(a: &[Dy; 9], b: &[Dy; 9]) -> [Dy; 9] {
    std::array::from_fn(|k| {
        let (i, j) = (k / 3, k % 3);
        a[3 * i].mul(&b[j]).add(&a[3 * i + 1].mul(&b[3 + j])).add(&a[3 * i + 2].mul(&b[6 + j]))
    })
}

pub fn exact_cross(a: &[Dy; 3], b: &[Dy; 3]) -> [Dy; 3] {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}

pub fn exact_dot(a: &[Dy; 3], b: &[Dy; 3]) -> [Dy; 1] {
    [a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))]
}

/// Run `cases` deterministic proptest cases, each handed its own RNG.
pub fn run_cases(cases: u32, f: impl Fn(&mut ChaCha8Rng) -> Result<(), String>) {
    use proptest::prelude::any;
    use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 64, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    runner
        .run(&any::<u64>(), |seed| {
            let mut r = rng(seed);
            f(&mut r).map_err(TestCaseError::fail)
        })
        .unwrap();
}

/// Physically consistent true parameters in the model's box: each body's mass
/// and inertia scaled by factors in `[1 − δ, 1 + δ]` (box vertices or inside,
/// shrunk by 1e-6 so rounding cannot leave the box), COM nominal.
pub fn sample_true(model: &waitr::model::Model, r: &mut impl Rng, vertex: bool) -> Vec<waitr::model::Inertial> {
    model
        .bodies_nominal()
        .zip(model.bodies_box())
        .map(|(nom, b)| {
            let d = b.mass.hi() / nom.mass - 1.0;
            let f = |r: &mut dyn rand::RngCore| if vertex { if r.gen_bool(0.5) { 1.0 - d } else { 1.0 + d } } else { r.gen_range(1.0 - d..=1.0 + d) } * 0.999_999;
            let (fm, fi) = (f(r), f(r));
            waitr::model::Inertial { mass: nom.mass * fm, com: nom.com, inertia: nom.inertia.map(|row| row.map(|x| x * fi)) }
        })
        .collect()
}

/// `‖C(q, q̇)‖_F` at the given parameters, from the passivity RNEA: column
/// `i` is the torque at `q̇_a = e_i`, `q̈_a = 0`, no gravity, less the torque
/// at `q̇_a = 0` (the damping `D q̇`, which uses the actual `q̇`).
pub fn c_norm(model: &waitr::model::Model, p: &[waitr::model::BodyParams<waitr::spatial::Float>], q: &[f64], qd: &[f64]) -> f64 {
    let n = q.len();
    let zero = vec![0.0; n];
    let tau = |qd_aux: &[f64]| waitr::dynamics::rnea(&waitr::spatial::Float, model, p, &waitr::dynamics::RneaInput { q, qd, qd_aux: Some(qd_aux), qdd: &zero, gravity: false }).tau;
    let damping = tau(&zero);
    (0..n)
        .map(|i| {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            tau(&e).iter().zip(&damping).map(|(x, d)| (x - d) * (x - d)).sum::<f64>()
        })
        .sum::<f64>()
        .sqrt()
}

/// A point of the ball of radius `b` in R^n (shrunk by 1e-6 so rounding stays
/// inside): on its surface (`surface`) or uniformly inside.
pub fn ball(r: &mut impl Rng, n: usize, b: f64, surface: bool) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
    let scale = if surface { 1.0 } else { r.gen_range(0.0..=1.0f64).powf(1.0 / n as f64) };
    v.iter().map(|x| x / norm * b * scale * 0.999_999).collect()
}

/// Minimise `f` from `(x, fx)` by coordinate descent over the coordinates
/// `dims`, steps `±step` halved until below `min_step`; `clamp(d, value)`
/// keeps coordinate `d` feasible. Returns the best point and value.
pub fn coordinate_descent(
    mut x: Vec<f64>,
    mut fx: f64,
    mut step: f64,
    min_step: f64,
    dims: std::ops::Range<usize>,
    clamp: impl Fn(usize, f64) -> f64,
    f: impl Fn(&[f64]) -> f64,
) -> (Vec<f64>, f64) {
    while step > min_step {
        let mut improved = false;
        for d in dims.clone() {
            for sgn in [-1.0, 1.0] {
                let mut y = x.clone();
                y[d] = clamp(d, y[d] + sgn * step);
                let v = f(&y);
                if v < fx {
                    fx = v;
                    x = y;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    (x, fx)
}
