//! Soundness of every polynomial-zonotope operation: random PZs (shared
//! indeterminates, zero and even exponents, tiny and huge magnitudes), points
//! of the indeterminate box (random and vertices) and of the remainder boxes,
//! true values computed exactly, containment asserted. Each test prints its
//! sample count and fails below 10,000.

mod common;

use common::exact::{fix_within, sin_cos, Dy};
use common::*;
use std::collections::HashMap;
use waitr::interval::Interval;
use waitr::pz::*;

const MIN: usize = 10_000;
const POINTS: usize = 32;

fn binary_suite<const A: usize, const B: usize, const O: usize>(
    name: &'static str,
    gen: GenOpts,
    op: impl Fn(&Pz<A>, &Pz<B>) -> Pz<O>,
    exact: impl Fn(&[Dy; A], &[Dy; B]) -> [Dy; O],
) {
    let tally = Tally::new(name);
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<A> = random_pz(r, gen);
        let q: Pz<B> = random_pz(r, gen);
        let (p0, q0) = (p.clone(), q.clone());
        let out = op(&p, &q);
        if p != p0 || q != q0 {
            return Err(format!("{name} mutated an input"));
        }
        out.check_invariants().map_err(|e| e.to_string())?;
        for _ in 0..POINTS {
            let x = random_point(r);
            let vp = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let vq = eval_point(&q, &x, &random_rem(r, q.remainder()));
            let v = exact(&vp, &vq);
            if !tally.check(contains_at(&out, &x, &v)) {
                return Err(format!("{name}: escape at {x:?}\np = {p:?}\nq = {q:?}\nout = {out:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_sum_contains_exact_sum() {
    binary_suite::<3, 3, 3>("pz_sum", GenOpts::default(), |p, q| p.add(q), |a, b| std::array::from_fn(|k| a[k].add(&b[k])));
}

#[test]
fn pz_sum_difference_contains_exact_difference() {
    binary_suite::<1, 1, 1>("pz_sum_difference", GenOpts::default(), |p, q| p.sub(q), |a, b| [a[0].sub(&b[0])]);
}

#[test]
fn pz_product_scalar_contains_exact_product() {
    binary_suite::<1, 1, 1>("pz_product_scalar", GenOpts::default(), |p, q| p.mul(q), |a, b| [a[0].mul(&b[0])]);
}

#[test]
fn pz_product_scalar_vector_contains_exact_product() {
    binary_suite::<1, 3, 3>("pz_product_scalar_vector", GenOpts::default(), |p, q| p.mul_coeffs(q), |a, b| {
        std::array::from_fn(|k| a[0].mul(&b[k]))
    });
}

#[test]
fn pz_product_matvec_contains_exact_product() {
    let gen = GenOpts { max_monomials: 6, ..GenOpts::default() };
    binary_suite::<9, 3, 3>("pz_product_matvec", gen, |m, v| m.mul_vec(v), exact_matvec);
}

#[test]
fn pz_product_matmat_contains_exact_product() {
    let gen = GenOpts { max_monomials: 6, ..GenOpts::default() };
    binary_suite::<9, 9, 9>("pz_product_matmat", gen, |a, b| a.mul_mat(b), exact_matmat);
}

#[test]
fn pz_product_cross_contains_exact_cross() {
    binary_suite::<3, 3, 3>("pz_product_cross", GenOpts::default(), |a, b| a.cross(b), exact_cross);
}

#[test]
fn pz_product_dot_contains_exact_dot() {
    binary_suite::<3, 3, 1>("pz_product_dot", GenOpts::default(), |a, b| a.dot(b), exact_dot);
}

/// A factor with no monomials (a point with a remainder) takes the product's
/// direct path: the result must still contain the exact product, and its
/// monomials must be exactly those of the other factor, in order, each with
/// coefficient `fl(B(g_i, c))` (nothing merged, nothing lost), on both sides.
#[test]
fn pz_product_with_a_constant_factor_equals_the_general_product() {
    let tally = Tally::new("pz_product_constant_factor");
    let structural = std::cell::Cell::new(0usize);
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<3> = random_pz(r, GenOpts::default());
        let q: Pz<3> = random_pz(r, GenOpts::default());
        let c = Pz::from_terms(q.center(), &[], q.remainder()).map_err(|e| e.to_string())?;
        let (left, right) = (p.cross(&c), c.cross(&p));
        for (out, p_left) in [(&left, true), (&right, false)] {
            out.check_invariants().map_err(|e| e.to_string())?;
            let expected: Vec<(Vec<(IndetId, u8)>, [f64; 3])> = (0..p.len())
                .map(|i| {
                    let (g, h) = (p.coeff(i), c.center());
                    let v = if p_left { [g[1] * h[2] - g[2] * h[1], g[2] * h[0] - g[0] * h[2], g[0] * h[1] - g[1] * h[0]] } else { [h[1] * g[2] - h[2] * g[1], h[2] * g[0] - h[0] * g[2], h[0] * g[1] - h[1] * g[0]] };
                    (p.monomial(i), v)
                })
                .filter(|(_, v)| v.iter().any(|&x| x != 0.0))
                .collect();
            let got: Vec<(Vec<(IndetId, u8)>, [f64; 3])> = (0..out.len()).map(|i| (out.monomial(i), out.coeff(i))).collect();
            if got != expected {
                return Err(format!("constant factor: monomials differ\np = {p:?}\nc = {c:?}\nout = {out:?}"));
            }
            structural.set(structural.get() + 1);
            for _ in 0..POINTS {
                let x = random_point(r);
                let vp = eval_point(&p, &x, &random_rem(r, p.remainder()));
                let vc = eval_point(&c, &x, &random_rem(r, c.remainder()));
                let v = if p_left { exact_cross(&vp, &vc) } else { exact_cross(&vc, &vp) };
                if !tally.check(contains_at(out, &x, &v)) {
                    return Err(format!("constant factor: escape at {x:?}\np = {p:?}\nc = {c:?}\nout = {out:?}"));
                }
            }
        }
        Ok(())
    });
    assert!(structural.get() > 0, "no case compared");
    tally.finish(MIN);
}

#[test]
fn pz_product_square_of_shared_pz() {
    // p·p with both factors at the same point (same remainder point too).
    let tally = Tally::new("pz_product_square");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<1> = random_pz(r, GenOpts::default());
        let out = p.sqr();
        for _ in 0..POINTS {
            let x = random_point(r);
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            if !tally.check(contains_at(&out, &x, &[v[0].mul(&v[0])])) {
                return Err(format!("square escape: p = {p:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

fn unary_suite<const A: usize, const O: usize>(
    name: &'static str,
    gen: GenOpts,
    op: impl Fn(&Pz<A>, &mut rand_chacha::ChaCha8Rng) -> Pz<O>,
    exact: impl Fn(&[Dy; A], &HashMap<waitr::pz::IndetId, f64>) -> [Dy; O],
) {
    let tally = Tally::new(name);
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<A> = random_pz(r, gen);
        let p0 = p.clone();
        let out = op(&p, r);
        if p != p0 {
            return Err(format!("{name} mutated its input"));
        }
        for _ in 0..POINTS {
            let x = random_point(r);
            let v = exact(&eval_point(&p, &x, &random_rem(r, p.remainder())), &x);
            if !tally.check(contains_at(&out, &x, &v)) {
                return Err(format!("{name}: escape\np = {p:?}\nout = {out:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_scale_interval_contains_every_factor() {
    // The factor is sampled inside the interval: ends and interior.
    let tally = Tally::new("pz_scale_interval");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<3> = random_pz(r, GenOpts::default());
        let (a, b) = (wild(r), wild(r));
        let iv = Interval::new(a.min(b), a.max(b)).unwrap();
        let out = p.scale_interval(iv);
        for t in 0..POINTS {
            let x = random_point(r);
            let s = match t % 3 {
                0 => iv.lo(),
                1 => iv.hi(),
                _ => iv.lo() + (iv.hi() - iv.lo()) * rand::Rng::gen_range(r, 0.0..1.0),
            };
            let s = s.clamp(iv.lo(), iv.hi());
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let v = v.map(|c| c.mul(&Dy::from_f64(s)));
            if !tally.check(contains_at(&out, &x, &v)) {
                return Err(format!("scale escape: s = {s}, p = {p:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_scale_outer_intervals_contains() {
    let tally = Tally::new("pz_scale_outer_intervals");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<1> = random_pz(r, GenOpts::default());
        let ivs: [Interval; 9] = std::array::from_fn(|_| {
            let (a, b) = (wild(r), wild(r));
            Interval::new(a.min(b), a.max(b)).unwrap()
        });
        let out = p.outer_intervals(&ivs);
        for _ in 0..POINTS {
            let x = random_point(r);
            let s: [f64; 9] = std::array::from_fn(|k| if rand::Rng::gen_bool(r, 0.5) { ivs[k].lo() } else { ivs[k].hi() });
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let v: [Dy; 9] = std::array::from_fn(|k| v[0].mul(&Dy::from_f64(s[k])));
            if !tally.check(contains_at(&out, &x, &v)) {
                return Err(format!("outer escape: p = {p:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_transpose_is_exact() {
    unary_suite::<9, 9>("pz_transpose", GenOpts::default(), |p, _| p.transpose(), |v, _| {
        std::array::from_fn(|k| v[(k % 3) * 3 + k / 3].clone())
    });
}

#[test]
fn pz_neg_is_exact() {
    unary_suite::<3, 3>("pz_neg", GenOpts::default(), |p, _| p.neg(), |v, _| v.clone().map(|c| c.neg()));
}

#[test]
fn pz_slice_contains_sliced_values() {
    // Slice a random subset of the pool at random values; the true value is
    // the original PZ at the point with those coordinates replaced.
    let tally = Tally::new("pz_slice");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<3> = random_pz(r, GenOpts::default());
        let pool = pool();
        let mut values: Vec<(IndetId, f64)> = Vec::new();
        for &v in &pool {
            if rand::Rng::gen_bool(r, 0.5) {
                values.push((v, moderate(r, 1.0)));
            }
        }
        let out = p.slice(&values).map_err(|e| e.to_string())?;
        if out.vars().iter().any(|v| values.iter().any(|(u, _)| u == v)) {
            return Err("a sliced indeterminate survived".into());
        }
        for _ in 0..POINTS {
            let mut x = random_point(r);
            let e = random_rem(r, p.remainder());
            for &(v, s) in &values {
                x.insert(v, s);
            }
            let v = eval_point(&p, &x, &e);
            if !tally.check(contains_at(&out, &x, &v)) {
                return Err(format!("slice escape: p = {p:?}, values = {values:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_restrict_contains_the_set_over_the_sub_range() {
    // Restrict one indeterminate of the pool to [lo, hi] (halves, random
    // sub-ranges, single points, the whole range); at a point x' of the new
    // box, the true value is the original PZ at x with x_v = c + d x'_v,
    // computed exactly, plus a point of the original remainder.
    let tally = Tally::new("pz_restrict");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<3> = random_pz(r, GenOpts::default());
        let pool = pool();
        let v = pool[rand::Rng::gen_range(r, 0..pool.len())];
        let (lo, hi) = match rand::Rng::gen_range(r, 0..5) {
            0 => (-1.0, 0.0),
            1 => (0.0, 1.0),
            2 => (-1.0, 1.0),
            3 => {
                let s = moderate(r, 1.0);
                (s, s)
            }
            _ => {
                let (a, b) = (moderate(r, 1.0), moderate(r, 1.0));
                (a.min(b), a.max(b))
            }
        };
        let out = p.restrict(v, lo, hi).map_err(|e| e.to_string())?;
        out.check_invariants().map_err(|e| e.to_string())?;
        let half = Dy::from_f64(0.5);
        let c = Dy::from_f64(lo).add(&Dy::from_f64(hi)).mul(&half);
        let d = Dy::from_f64(hi).sub(&Dy::from_f64(lo)).mul(&half);
        for _ in 0..POINTS {
            let xp = random_point(r);
            let mut x: HashMap<IndetId, Dy> = xp.iter().map(|(u, s)| (*u, Dy::from_f64(*s))).collect();
            x.insert(v, c.add(&d.mul(&Dy::from_f64(xp[&v]))));
            let e = random_rem(r, p.remainder());
            let poly = eval_poly_exact(&p, &x);
            let value: [Dy; 3] = std::array::from_fn(|k| poly[k].add(&Dy::from_f64(e[k])));
            if !tally.check(contains_at(&out, &xp, &value)) {
                return Err(format!("restrict escape: v = {v:?}, [{lo}, {hi}], x' = {xp:?}\np = {p:?}\nout = {out:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_restrict_many_gives_each_range_its_own_restriction() {
    // Several ranges at once (halves, quarters, points, the whole range):
    // each result is the one `restrict` gives for that range alone, to the
    // bit, whatever the other ranges are.
    let compared = std::sync::atomic::AtomicUsize::new(0);
    run_cases(200, |r| {
        let p: Pz<3> = random_pz(r, GenOpts::default());
        let pool = pool();
        let v = pool[rand::Rng::gen_range(r, 0..pool.len())];
        let count = rand::Rng::gen_range(r, 1..6);
        let ranges: Vec<(f64, f64)> = (0..count)
            .map(|_| match rand::Rng::gen_range(r, 0..4) {
                0 => (-1.0, 1.0),
                1 => {
                    let s = moderate(r, 1.0);
                    (s, s)
                }
                _ => {
                    let (a, b) = (moderate(r, 1.0), moderate(r, 1.0));
                    (a.min(b), a.max(b))
                }
            })
            .collect();
        let many = p.restrict_many(v, &ranges).map_err(|e| e.to_string())?;
        if many.len() != ranges.len() {
            return Err(format!("{} results for {} ranges", many.len(), ranges.len()));
        }
        for (&(lo, hi), got) in ranges.iter().zip(&many) {
            let want = p.restrict(v, lo, hi).map_err(|e| e.to_string())?;
            let bits = |q: &Pz<3>| (q.center().map(f64::to_bits), q.remainder().map(f64::to_bits), (0..q.len()).map(|i| (q.monomial(i), q.coeff(i).map(f64::to_bits))).collect::<Vec<_>>());
            if bits(got) != bits(&want) {
                return Err(format!("[{lo}, {hi}] among {ranges:?}: {got:?} vs {want:?}"));
            }
            compared.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        Ok(())
    });
    let compared = compared.into_inner();
    assert!(compared >= 200, "{compared}");
    let t = IndetId::time(0);
    let p = Pz::from_terms([1.0], &[(vec![(t, 1)], [2.0])], [0.0]).unwrap();
    assert!(p.restrict_many(t, &[(0.0, 0.5), (0.5, 1.5)]).is_err(), "a bad range among good ones");
}

#[test]
fn pz_restrict_to_a_half_rescales_exactly_and_rejects_bad_ranges() {
    // 1 + 2t + 4t² over t ∈ [0, 1], with t = (1 + t')/2, is exactly
    // 3 + 3t' + t'²: the restriction keeps these coefficients up to the
    // rounding of its sums, which goes to the remainder.
    let t = IndetId::time(0);
    let p = Pz::from_terms([1.0], &[(vec![(t, 1)], [2.0]), (vec![(t, 2)], [4.0])], [0.0]).unwrap();
    let out = p.restrict(t, 0.0, 1.0).unwrap();
    let near = |x: f64, y: f64| (x - y).abs() <= 1e-14;
    assert!(near(out.center()[0], 3.0), "{out:?}");
    assert_eq!(out.len(), 2, "{out:?}");
    assert!(out.monomial(0) == vec![(t, 1)] && near(out.coeff(0)[0], 3.0), "{out:?}");
    assert!(out.monomial(1) == vec![(t, 2)] && near(out.coeff(1)[0], 1.0), "{out:?}");
    assert!(out.remainder()[0] > 0.0 && out.remainder()[0] < 1e-13, "{:?}", out.remainder());
    // A point range removes the indeterminate: 1 + 2(0.5) + 4(0.25) = 3.
    let point = p.restrict(t, 0.5, 0.5).unwrap();
    assert!(point.is_empty() && near(point.center()[0], 3.0) && point.remainder()[0] < 1e-13, "{point:?}");
    for (lo, hi) in [(0.5, 0.25), (-1.5, 0.0), (0.0, 1.0000001), (f64::NAN, 0.0)] {
        assert!(p.restrict(t, lo, hi).is_err(), "accepted [{lo}, {hi}]");
    }
    // An indeterminate that does not occur leaves the set as it is.
    assert_eq!(p.restrict(IndetId::k(0), -1.0, 0.0).unwrap(), p);
}

#[test]
fn pz_slice_rejects_values_outside_unit_box() {
    let p = Pz::scalar_linear(1.0, 2.0, IndetId::k(0));
    for bad in [1.0000001, -1.5, f64::NAN, f64::INFINITY] {
        assert!(p.slice(&[(IndetId::k(0), bad)]).is_err(), "accepted slice value {bad}");
    }
    assert!(p.slice(&[(IndetId::k(0), 1.0)]).is_ok());
}

#[test]
fn pz_slice_k_gradient_matches_finite_differences() {
    let mut checked = 0;
    run_cases(300, |r| {
        let gen = GenOpts { wild: false, vars: 4, ..GenOpts::default() };
        let p: Pz<3> = random_pz(r, gen);
        let k: Vec<f64> = (0..4).map(|_| rand::Rng::gen_range(r, -0.9..0.9)).collect();
        let s = p.slice_k(&k).map_err(|e| e.to_string())?;
        let h = 1e-6;
        for j in 0..4 {
            let (mut kp, mut km) = (k.clone(), k.clone());
            kp[j] += h;
            km[j] -= h;
            let cp = p.slice_k(&kp).unwrap().sliced.center();
            let cm = p.slice_k(&km).unwrap().sliced.center();
            for c in 0..3 {
                let fd = (cp[c] - cm[c]) / (2.0 * h);
                let an = s.grad[j][c];
                let scale = 1.0 + p.coeffs_abs_max();
                if (fd - an).abs() > 1e-6 * scale {
                    return Err(format!("gradient {j},{c}: analytic {an} vs finite difference {fd}"));
                }
            }
        }
        Ok(())
    });
    checked += 300;
    assert!(checked > 0);
}

trait CoeffsAbsMax {
    fn coeffs_abs_max(&self) -> f64;
}
impl<const N: usize> CoeffsAbsMax for Pz<N> {
    fn coeffs_abs_max(&self) -> f64 {
        (0..self.len()).flat_map(|i| self.coeff(i)).fold(0.0, |a, x| a.max(x.abs()))
    }
}

#[test]
fn pz_bounds_contain_every_point() {
    let tally = Tally::new("pz_bounds");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<3> = random_pz(r, GenOpts::default());
        let iv = p.interval();
        for _ in 0..POINTS {
            let x = random_point(r);
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let ok = (0..3).all(|k| {
                let lo_ok = iv[k].lo() == f64::NEG_INFINITY || Dy::from_f64(iv[k].lo()).le(&v[k]);
                let hi_ok = iv[k].hi() == f64::INFINITY || v[k].le(&Dy::from_f64(iv[k].hi()));
                lo_ok && hi_ok
            });
            if !tally.check(ok) {
                return Err(format!("bounds escape: p = {p:?}, iv = {iv:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_bounds_even_tightening() {
    // 1 + 2 x² − 3 y⁴ z²  ranges over [1 − 3, 1 + 2] = [-2, 3], not [-4, 6].
    let (x, y, z) = (IndetId::k(0), IndetId::k(1), IndetId::time(0));
    let p = Pz::from_terms([1.0], &[(vec![(x, 2)], [2.0]), (vec![(y, 4), (z, 2)], [-3.0])], [0.0]).unwrap();
    let iv = p.to_interval();
    assert!(iv.lo() <= -2.0 && iv.lo() > -2.0 - 1e-12, "{iv}");
    assert!(iv.hi() >= 3.0 && iv.hi() < 3.0 + 1e-12, "{iv}");
    // An odd exponent anywhere in the monomial disables the tightening.
    let q = Pz::from_terms([0.0], &[(vec![(x, 2), (y, 1)], [2.0])], [0.0]).unwrap();
    assert!(q.to_interval().lo() <= -2.0);
}

#[test]
fn pz_bounds_large_center_does_not_cancel_width() {
    // Known failure of other libraries: radius computed as (|c| + Σ|g|) − |c|
    // rounds to zero when |c| ≫ Σ|g|.
    for c in [1e17, -1e17, 3.0e300, 1e20] {
        let p = Pz::scalar_linear(c, 1.0, IndetId::k(0));
        let iv = p.to_interval();
        let (lo, hi) = (Dy::from_f64(iv.lo()), Dy::from_f64(iv.hi()));
        let (cm1, cp1) = (Dy::from_f64(c).sub(&Dy::from_int(1)), Dy::from_f64(c).add(&Dy::from_int(1)));
        assert!(lo.le(&cm1) && cp1.le(&hi), "interval {iv} of {c} ± 1 lost the width");
    }
}

#[test]
fn pz_reduce_contains_input() {
    let tally = Tally::new("pz_reduce");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let gen = GenOpts { max_monomials: 14, ..GenOpts::default() };
        let p: Pz<3> = random_pz(r, gen);
        let opts = ReduceOptions {
            threshold: if rand::Rng::gen_bool(r, 0.5) { wild(r).abs() } else { 0.0 },
            max_monomials: rand::Rng::gen_range(r, 0..8),
            max_degree: rand::Rng::gen_range(r, 1..=5),
        };
        let p0 = p.clone();
        let out = p.reduce(&opts);
        if p != p0 {
            return Err("reduce mutated its input".into());
        }
        if out.len() > opts.max_monomials {
            return Err(format!("reduce kept {} > {} monomials", out.len(), opts.max_monomials));
        }
        for _ in 0..POINTS {
            let x = random_point(r);
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            if !tally.check(contains_at(&out, &x, &v)) {
                return Err(format!("reduce escape: p = {p:?}, opts = {opts:?}, out = {out:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_reduce_folds_non_k_terms_first() {
    let (k0, t) = (IndetId::k(0), IndetId::time(0));
    // A small k-only monomial survives while a larger mixed one is folded.
    let p = Pz::from_terms(
        [0.0],
        &[(vec![(k0, 1)], [0.1]), (vec![(k0, 1), (t, 1)], [5.0]), (vec![(t, 2)], [7.0])],
        [0.0],
    )
    .unwrap();
    let out = p.reduce(&ReduceOptions { max_monomials: 1, ..ReduceOptions::default() });
    assert_eq!(out.len(), 1);
    assert_eq!(out.monomial(0), vec![(k0, 1)]);
    // 5 k t folds to ±5; 7 t² (all even) to 3.5 ± 3.5.
    assert_eq!(out.center(), [3.5]);
    assert!(out.remainder()[0] >= 8.5 && out.remainder()[0] < 8.5 + 1e-12);
}

#[test]
fn pz_reduce_cora_test_vector() {
    // CORA's unit test of `reduce` (test 2), ⟨c, G, GI, E⟩ with
    // c = (0, 0), G = [[0,3,1,1],[2,0,1,-3]], E = [[1,0,1,2],[0,1,1,0]],
    // GI = [[-1,-4],[-2,-1]]. Independent generators become dependent ones on
    // indeterminates of their own (exact). CORA's order-2 result keeps (3, 0)·α2
    // and (-4, -1), and encloses the rest in a box: c = (0.5, -1.5), radius
    // (2.5, 6.5); the all-even α1² (1, -3) moves the centre by half of itself.
    let (a1, a2) = (IndetId::k(0), IndetId::k(1));
    let (b1, b2) = (IndetId::new(IndetKind::Fresh, 0), IndetId::new(IndetKind::Fresh, 1));
    let terms = vec![
        (vec![(a1, 1)], [0.0, 2.0]),
        (vec![(a2, 1)], [3.0, 0.0]),
        (vec![(a1, 1), (a2, 1)], [1.0, 1.0]),
        (vec![(a1, 2)], [1.0, -3.0]),
        (vec![(b1, 1)], [-1.0, -2.0]),
        (vec![(b2, 1)], [-4.0, -1.0]),
    ];
    let p = Pz::<2>::from_terms([0.0, 0.0], &terms, [0.0, 0.0]).unwrap();
    let keep = |m: &[(IndetId, u8)]| m == [(a2, 1)] || m == [(b2, 1)];
    let which: Vec<bool> = (0..p.len()).map(|i| !keep(&p.monomial(i))).collect();
    let out = p.fold(&which);
    assert_eq!(out.center(), [0.5, -1.5], "the even term must move the centre by half of itself, once");
    // Remainders are rounded outward: at most a few ulps above the exact box.
    let rem = out.remainder();
    assert!(rem[0] >= 2.5 && rem[0] <= 2.5 * (1.0 + 1e-14), "{rem:?}");
    assert!(rem[1] >= 6.5 && rem[1] <= 6.5 * (1.0 + 1e-14), "{rem:?}");
    assert_eq!(out.len(), 2);
    // And the general reduction to two monomials contains the input set.
    let red = p.reduce(&ReduceOptions { max_monomials: 2, ..ReduceOptions::default() });
    let tally = Tally::new("pz_reduce_cora");
    let mut r = rng(7);
    for _ in 0..MIN {
        let x = random_point(&mut r);
        let v = eval_point(&p, &x, &[0.0, 0.0]);
        assert!(tally.check(contains_at(&out, &x, &v) && contains_at(&red, &x, &v)));
    }
    tally.finish(MIN);
}

fn taylor_suite(name: &'static str, cos: bool) {
    let tally = Tally::new(name);
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let scale = [0.01, 0.3, 1.0, 3.0][rand::Rng::gen_range(r, 0..4)];
        let gen = GenOpts { wild: false, scale, max_monomials: 6, max_exponent: 3, ..GenOpts::default() };
        let mut p: Pz<1> = random_pz(r, gen);
        p = p.add_const([moderate(r, 6.0)]);
        let degree = rand::Rng::gen_range(r, 0..=6);
        let remainder = if rand::Rng::gen_bool(r, 0.5) {
            RemainderAs::Independent
        } else {
            RemainderAs::Indeterminate(IndetId::new(IndetKind::Taylor, 100))
        };
        let opts = TaylorOptions { degree, remainder };
        let out = if cos { p.cos(&opts) } else { p.sin(&opts) };
        for _ in 0..POINTS {
            let mut x = random_point(r);
            x.insert(IndetId::new(IndetKind::Taylor, 100), moderate(r, 1.0));
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let (s, c) = sin_cos(&v[0]);
            let f = if cos { c } else { s };
            let poly = eval_poly(&out, &x);
            // With the remainder as an indeterminate, the enclosure must hold
            // for some value of it; check the whole range of that monomial.
            let ok = match remainder {
                RemainderAs::Independent => fix_within(&f, &poly[0], out.remainder()[0]),
                RemainderAs::Indeterminate(id) => {
                    // The remainder is `rad · x_id` (affine in x_id, which no
                    // other monomial uses): the true value must lie between
                    // the slices at x_id = ±1, widened by the remainder.
                    let at = |t: f64| {
                        let mut xx = x.clone();
                        xx.insert(id, t);
                        eval_poly(&out, &xx)[0].clone()
                    };
                    let (a, b) = (at(-1.0), at(1.0));
                    let (lo, hi) = if a.le(&b) { (a, b) } else { (b, a) };
                    let rem = Dy::from_f64(out.remainder()[0]);
                    lo.sub(&rem).le(&f.lo_dy()) && f.hi_dy().le(&hi.add(&rem))
                }
            };
            if !tally.check(ok) {
                return Err(format!("{name} escape: degree {degree}, p = {p:?}, out = {out:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_taylor_sin_contains_true_sine() {
    taylor_suite("pz_taylor_sin", false);
}

#[test]
fn pz_taylor_cos_contains_true_cosine() {
    taylor_suite("pz_taylor_cos", true);
}

#[test]
fn pz_taylor_sin_cos_together_equal_each_alone_bit_for_bit() {
    // `sin_cos` shares the powers of P − c; it must change no float. `{:?}`
    // prints every f64 in full (and −0 apart from +0).
    let tally = Tally::new("pz_taylor_sin_cos_shared_powers");
    run_cases(MIN as u32 + 8, |r| {
        let scale = [0.01, 0.3, 1.0, 3.0, 1e200][rand::Rng::gen_range(r, 0..5)];
        let gen = GenOpts { wild: false, scale, max_monomials: 8, max_exponent: 3, ..GenOpts::default() };
        let p: Pz<1> = random_pz::<1>(r, gen).add_const([moderate(r, 6.0)]);
        let remainder = |r: &mut _, id| if rand::Rng::gen_bool(r, 0.5) { RemainderAs::Independent } else { RemainderAs::Indeterminate(IndetId::new(IndetKind::Taylor, id)) };
        let so = TaylorOptions { degree: rand::Rng::gen_range(r, 0..=4), remainder: remainder(r, 10) };
        let co = TaylorOptions { degree: rand::Rng::gen_range(r, 0..=4), remainder: remainder(r, 11) };
        let (s, c) = p.sin_cos(&so, &co);
        let same = format!("{s:?}") == format!("{:?}", p.sin(&so)) && format!("{c:?}") == format!("{:?}", p.cos(&co));
        if !tally.check(same) {
            return Err(format!("sin_cos differs from sin and cos: p = {p:?}, {so:?}, {co:?}"));
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_taylor_remainder_keeps_its_sign_and_magnitude() {
    // Around c = -π/2 the second derivative of sin is +1 and the third is 0:
    // a remainder that lost an absolute value would cut off one side.
    let tally = Tally::new("pz_taylor_remainder_sign");
    for &c in &[-1.5707963267948966, 1.5707963267948966, 0.0, 3.0, -3.0] {
        for degree in 0..=4 {
            for &g in &[0.5, 1.0] {
                let p = Pz::scalar_linear(c, g, IndetId::k(0));
                for cos in [false, true] {
                    let opts = TaylorOptions { degree, remainder: RemainderAs::Independent };
                    let out = if cos { p.cos(&opts) } else { p.sin(&opts) };
                    for i in 0..=200 {
                        let xk = -1.0 + i as f64 / 100.0;
                        let x: HashMap<_, _> = [(IndetId::k(0), xk)].into();
                        let v = eval_point(&p, &x, &[0.0]);
                        let (s, co) = sin_cos(&v[0]);
                        let f = if cos { co } else { s };
                        assert!(tally.check(fix_within(&f, &eval_poly(&out, &x)[0], out.remainder()[0])), "c={c} d={degree} g={g} x={xk}");
                    }
                }
            }
        }
    }
    tally.finish(MIN);
}

#[test]
fn pz_rotation_contains_true_rotation() {
    let tally = Tally::new("pz_rotation");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let axis = match rand::Rng::gen_range(r, 0..4) {
            0 => [0.0, 0.0, 1.0],
            1 => [0.0, -1.0, 0.0],
            2 => [1.0, 0.0, 0.0],
            _ => {
                let a: [f64; 3] = std::array::from_fn(|_| rand::Rng::gen_range(r, -1.0..1.0));
                let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-3);
                a.map(|x| x / n)
            }
        };
        let gen = GenOpts { wild: false, scale: 0.2, max_monomials: 4, max_exponent: 2, ..GenOpts::default() };
        let p: Pz<1> = random_pz::<1>(r, gen).add_const([moderate(r, 3.0)]);
        let opts = TaylorOptions { degree: rand::Rng::gen_range(r, 0..=4), remainder: RemainderAs::Independent };
        let out = p.rotation(axis, &opts, &opts);
        let ax = axis.map(Dy::from_f64);
        let zero = Dy::zero();
        let k = [zero.clone(), ax[2].neg(), ax[1].clone(), ax[2].clone(), zero.clone(), ax[0].neg(), ax[1].neg(), ax[0].clone(), zero];
        let k2 = exact_matmat(&k, &k);
        for _ in 0..POINTS {
            let x = random_point(r);
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let (s, c) = sin_cos(&v[0]);
            let poly = eval_poly(&out, &x);
            let mut ok = true;
            for e in 0..9 {
                let base = if e % 4 == 0 { Dy::from_int(1) } else { Dy::zero() }.add(&k2[e]);
                let rem = Dy::from_f64(out.remainder()[e]);
                for sv in [s.lo_dy(), s.hi_dy()] {
                    for cv in [c.lo_dy(), c.hi_dy()] {
                        let val = base.add(&sv.mul(&k[e])).sub(&cv.mul(&k2[e]));
                        ok &= val.sub(&poly[e]).abs().le(&rem);
                    }
                }
            }
            if !tally.check(ok) {
                return Err(format!("rotation escape: axis {axis:?}, p = {p:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_from_interval_contains_the_box() {
    let tally = Tally::new("pz_from_interval");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let ivs: [Interval; 3] = std::array::from_fn(|_| {
            let (a, b) = (wild(r), wild(r));
            Interval::new(a.min(b), a.max(b)).unwrap()
        });
        let mut reg = IndetRegistry::new();
        let fresh = Pz::from_intervals(ivs, IntervalAs::Fresh(&mut reg)).map_err(|e| e.to_string())?;
        let boxed = Pz::from_intervals(ivs, IntervalAs::Remainder).map_err(|e| e.to_string())?;
        for _ in 0..POINTS {
            let v: [Dy; 3] = std::array::from_fn(|k| {
                let t: f64 = rand::Rng::gen_range(r, 0.0..=1.0);
                let s = match rand::Rng::gen_range(r, 0..3) { 0 => ivs[k].lo(), 1 => ivs[k].hi(), _ => (ivs[k].lo() + t * (ivs[k].hi() - ivs[k].lo())).clamp(ivs[k].lo(), ivs[k].hi()) };
                Dy::from_f64(s)
            });
            // For the fresh form the point must be reachable by some x: check
            // the interval hull of the PZ (exact per component, no sharing).
            let hull = fresh.interval();
            let ok_fresh = (0..3).all(|k| Dy::from_f64(hull[k].lo()).le(&v[k]) && v[k].le(&Dy::from_f64(hull[k].hi())));
            let ok_box = contains_at(&boxed, &HashMap::new(), &v);
            if !tally.check(ok_fresh && ok_box) {
                return Err(format!("from_interval escape: {ivs:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

/// `from_interval_poly2` holds `Σ c_ab x^a y^b` for coefficients anywhere in
/// their intervals (ends and interior, some point intervals) at sampled
/// points, in exact arithmetic, with the indeterminates in either order.
#[test]
fn pz_from_interval_poly2_contains_every_choice_of_coefficients() {
    let tally = Tally::new("pz_from_interval_poly2");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let coeffs: [[Interval; 2]; 4] = std::array::from_fn(|_| {
            std::array::from_fn(|_| {
                let (a, b) = (wild(r), wild(r));
                if rand::Rng::gen_range(r, 0..4) == 0 { Interval::point(a) } else { Interval::new(a.min(b), a.max(b)).unwrap() }
            })
        });
        let (x, y) = if rand::Rng::gen_bool(r, 0.5) { (IndetId::time(3), IndetId::k(2)) } else { (IndetId::k(2), IndetId::time(3)) };
        let p = Pz::<1>::from_interval_poly2(x, y, &coeffs).map_err(|e| e.to_string())?;
        for _ in 0..POINTS {
            let pick = |r: &mut rand_chacha::ChaCha8Rng, iv: Interval| {
                let t: f64 = rand::Rng::gen_range(r, 0.0..=1.0);
                Dy::from_f64(match rand::Rng::gen_range(r, 0..3) { 0 => iv.lo(), 1 => iv.hi(), _ => (iv.lo() + t * (iv.hi() - iv.lo())).clamp(iv.lo(), iv.hi()) })
            };
            let (xv, yv): (f64, f64) = (rand::Rng::gen_range(r, -1.0..=1.0), rand::Rng::gen_range(r, -1.0..=1.0));
            let mut value = Dy::zero();
            for (a, row) in coeffs.iter().enumerate() {
                for (b, iv) in row.iter().enumerate() {
                    value = value.add(&pick(r, *iv).mul(&Dy::from_f64(xv).powi(a as u32)).mul(&Dy::from_f64(yv).powi(b as u32)));
                }
            }
            let at: HashMap<IndetId, f64> = [(x, xv), (y, yv)].into_iter().collect();
            if !tally.check(contains_at(&p, &at, &[value])) {
                return Err(format!("from_interval_poly2 escape: {coeffs:?} at ({xv}, {yv})"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
    assert!(Pz::<1>::from_interval_poly2(IndetId::k(0), IndetId::k(0), &[[Interval::ONE]]).is_err());
    assert!(Pz::<1>::from_interval_poly2(IndetId::k(0), IndetId::k(1), &[[Interval::ENTIRE]]).is_err());
}

/// `only_in` with a `lanes_where` mask says what reading the monomial
/// factor by factor says, over rows of one and two words.
#[test]
fn pz_only_in_agrees_with_the_monomials_factors() {
    let mut r = rng(23);
    let (mut monomials, mut inside) = (0, 0);
    for case in 0..2_000 {
        let p: Pz<1> = random_pz(&mut r, GenOpts { max_monomials: 12, vars: 11, ..GenOpts::default() });
        // Alternate the sets tested: the k's, and the k's with the time.
        let keep = |v: IndetId| v.is_k() || (case % 2 == 1 && v.kind() == IndetKind::Time);
        let mask = p.lanes_where(keep);
        for i in 0..p.len() {
            let want = p.monomial(i).iter().all(|&(v, _)| keep(v));
            assert_eq!(p.only_in(i, &mask), want, "case {case}, monomial {i}: {:?}", p.monomial(i));
            monomials += 1;
            inside += usize::from(want);
        }
    }
    assert!(monomials > 5_000 && inside > 200 && inside < monomials / 2, "{inside} of {monomials} monomials inside");
}

#[test]
fn pz_exponent_overflow_at_limit_is_enclosed() {
    let (x, y) = (IndetId::k(0), IndetId::k(1));
    // x^127 is representable; x^127 · x is not and must be enclosed, never
    // wrapped into y (the neighbouring lane) or dropped.
    let a = Pz::from_terms([0.0], &[(vec![(x, MAX_DEGREE)], [2.0])], [0.0]).unwrap();
    let b = Pz::from_terms([0.0], &[(vec![(x, 1)], [3.0]), (vec![(y, 1)], [0.5])], [0.0]).unwrap();
    let out = a.mul(&b);
    for i in 0..out.len() {
        let m = out.monomial(i);
        assert!(m.iter().all(|&(_, e)| e <= MAX_DEGREE), "exponent above the maximum: {m:?}");
        assert_ne!(m, vec![(y, 1)], "overflow carried into the next indeterminate");
    }
    // x^127 · y survives exactly; x^128 (coefficient 6) is in the remainder.
    assert!((0..out.len()).any(|i| out.monomial(i) == vec![(x, MAX_DEGREE), (y, 1)]));
    assert!(out.remainder()[0] >= 6.0);
    let tally = Tally::new("pz_exponent_overflow");
    let mut r = rng(11);
    for t in 0..MIN {
        let mut pt = random_point(&mut r);
        if t % 4 == 0 {
            pt.insert(x, if t % 8 == 0 { 1.0 } else { -1.0 });
        }
        let va = eval_point(&a, &pt, &[0.0]);
        let vb = eval_point(&b, &pt, &[0.0]);
        assert!(tally.check(contains_at(&out, &pt, &[va[0].mul(&vb[0])])));
    }
    tally.finish(MIN);
    // x^64 · x^63 = x^127 exactly, no folding.
    let c = Pz::from_terms([0.0], &[(vec![(x, 64)], [1.0])], [0.0]).unwrap();
    let d = Pz::from_terms([0.0], &[(vec![(x, 63)], [1.0])], [0.0]).unwrap();
    let e = c.mul(&d);
    assert_eq!(e.len(), 1);
    assert_eq!(e.monomial(0), vec![(x, MAX_DEGREE)]);
    assert!(e.remainder()[0] <= 1e-15, "only rounding may go into the remainder");
    // Constructing an exponent above the maximum is refused.
    assert!(Pz::from_terms([0.0], &[(vec![(x, 128)], [1.0])], [0.0]).is_err());
}

#[test]
fn pz_inputs_with_nan_or_infinity_are_refused() {
    let x = IndetId::k(0);
    assert!(Pz::<1>::from_terms([f64::NAN], &[], [0.0]).is_err());
    assert!(Pz::<1>::from_terms([0.0], &[(vec![(x, 1)], [f64::INFINITY])], [0.0]).is_err());
    assert!(Pz::<1>::from_terms([0.0], &[], [-1.0]).is_err());
    assert!(Pz::<1>::from_terms([0.0], &[], [f64::NAN]).is_err());
    assert!(Pz::from_interval(Interval::ENTIRE, IntervalAs::Remainder).is_err());
}

#[test]
fn pz_suite_detects_a_dropped_remainder() {
    // The checker itself must be able to fail: the product without its
    // remainder is not an enclosure, and sampling has to find that out.
    let mut escapes = 0;
    let mut checked = 0;
    let mut r = rng(5);
    for _ in 0..200 {
        let gen = GenOpts { wild: false, ..GenOpts::default() };
        let p: Pz<1> = random_pz(&mut r, gen);
        let q: Pz<1> = random_pz(&mut r, gen);
        let out = p.mul(&q);
        if out.remainder()[0] == 0.0 {
            continue;
        }
        let terms: Vec<_> = (0..out.len()).map(|i| (out.monomial(i), out.coeff(i))).collect();
        let broken = Pz::from_terms(out.center(), &terms, [0.0]).unwrap();
        for _ in 0..16 {
            let x = random_point(&mut r);
            let v = [eval_point(&p, &x, &random_rem(&mut r, p.remainder()))[0]
                .mul(&eval_point(&q, &x, &random_rem(&mut r, q.remainder()))[0])];
            checked += 1;
            if !contains_at(&broken, &x, &v) {
                escapes += 1;
            }
        }
    }
    assert!(checked > 1000, "checked {checked}");
    assert!(escapes > 0, "the suite could not tell a broken enclosure from a sound one");
}

#[test]
fn pz_from_terms_merges_equal_monomials_soundly() {
    // Equal monomials given twice are added; the rounding of the sum must be
    // in the remainder. Compare with the exact sum of the terms as given.
    let tally = Tally::new("pz_from_terms_merge");
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let pool = pool();
        let mut terms: Vec<(Vec<(IndetId, u8)>, [f64; 1])> = Vec::new();
        let base = [(pool[0], 1u8)];
        for _ in 0..rand::Rng::gen_range(r, 1..8) {
            let mono = if rand::Rng::gen_bool(r, 0.6) { base.to_vec() } else { vec![(pool[rand::Rng::gen_range(r, 0..pool.len())], 2)] };
            terms.push((mono, [wild(r)]));
        }
        if rand::Rng::gen_bool(r, 0.3) {
            terms.push((vec![], [wild(r)])); // a constant term merges into the centre
        }
        let c0 = wild(r);
        let p = Pz::from_terms([c0], &terms, [0.0]).map_err(|e| e.to_string())?;
        for _ in 0..POINTS {
            let x = random_point(r);
            let mut v = Dy::from_f64(c0);
            for (mono, g) in &terms {
                let mut m = Dy::from_f64(g[0]);
                for (id, e) in mono {
                    m = m.mul(&Dy::from_f64(x[id]).powi(*e as u32));
                }
                v = v.add(&m);
            }
            if !tally.check(contains_at(&p, &x, &[v])) {
                return Err(format!("from_terms merge escape: {terms:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_add_const_contains_exact_shift() {
    unary_suite::<1, 1>("pz_add_const", GenOpts::default(), |p, _| p.add_const([3.25e7]), |v, _| [v[0].add(&Dy::from_f64(3.25e7))]);
}

#[test]
fn pz_product_powi_contains_exact_power() {
    let gen = GenOpts { max_monomials: 4, ..GenOpts { wild: false, ..GenOpts::default() } };
    unary_suite::<1, 1>("pz_product_powi", gen, |p, _| p.powi(3), |v, _| [v[0].powi(3)]);
}

#[test]
fn pz_taylor_huge_input_falls_back_to_unit_interval() {
    // (P − c)^(d+1) overflows: the enclosure must be [-1, 1], not a panic.
    let p = Pz::scalar_linear(0.5, 1e200, IndetId::k(0));
    for degree in 0..4 {
        for remainder in [RemainderAs::Independent, RemainderAs::Indeterminate(IndetId::new(IndetKind::Taylor, 1))] {
            let s = p.sin(&TaylorOptions { degree, remainder });
            let iv = s.to_interval();
            assert!(iv.lo() <= -1.0 && iv.hi() >= 1.0, "degree {degree}: {iv}");
        }
    }
}

#[test]
fn pz_rotation_with_indeterminate_remainders_contains_true_rotation() {
    let tally = Tally::new("pz_rotation_indeterminate");
    let (ts, tc) = (IndetId::new(IndetKind::Taylor, 200), IndetId::new(IndetKind::Taylor, 201));
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let gen = GenOpts { wild: false, scale: 0.2, max_monomials: 3, max_exponent: 2, vars: 4, ..GenOpts::default() };
        let p: Pz<1> = random_pz::<1>(r, gen).add_const([moderate(r, 3.0)]);
        let so = TaylorOptions { degree: 2, remainder: RemainderAs::Indeterminate(ts) };
        let co = TaylorOptions { degree: 2, remainder: RemainderAs::Indeterminate(tc) };
        let out = p.rotation([0.0, 0.0, 1.0], &so, &co);
        for _ in 0..POINTS {
            let x = random_point(r);
            let v = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let (s, c) = sin_cos(&v[0]);
            // R = [[c, -s, 0], [s, c, 0], [0, 0, 1]]: some values of the two
            // remainder indeterminates must reproduce it; entries are affine in
            // them, so check every entry against its hull over both.
            let mut ok = true;
            for (e, want) in [(0usize, c.clone()), (4, c.clone()), (3, s.clone())] {
                let mut lo = None::<Dy>;
                let mut hi = None::<Dy>;
                for a in [-1.0, 1.0] {
                    for b in [-1.0, 1.0] {
                        let mut xx = x.clone();
                        xx.insert(ts, a);
                        xx.insert(tc, b);
                        let val = eval_poly(&out, &xx)[e].clone();
                        lo = Some(match lo { Some(l) if l.le(&val) => l, _ => val.clone() });
                        hi = Some(match hi { Some(h) if val.le(&h) => h, _ => val });
                    }
                }
                let rem = Dy::from_f64(out.remainder()[e]);
                ok &= lo.unwrap().sub(&rem).le(&want.lo_dy()) && want.hi_dy().le(&hi.unwrap().add(&rem));
            }
            if !tally.check(ok) {
                return Err(format!("rotation (indeterminate remainders) escape: p = {p:?}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

/// `product_with_cutoff` under `Op` on operands large enough (≥ 1024 pairs)
/// for the cutoff path, at a cutoff drawn from `rels` per case.
fn cutoff_suite<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>>(name: &'static str, rels: &[f64], exact: impl Fn(&[Dy; A], &[Dy; B]) -> [Dy; O]) {
    let gen = GenOpts { max_monomials: 48, ..GenOpts::default() };
    let tally = Tally::new(name);
    run_cases((MIN / POINTS) as u32 + 8, |r| {
        let p: Pz<A> = random_pz(r, gen);
        let q: Pz<B> = random_pz(r, gen);
        let rel = rels[rand::Rng::gen_range(r, 0..rels.len())];
        let out = product_with_cutoff::<A, B, O, Op>(&p, &q, rel);
        out.check_invariants().map_err(|e| e.to_string())?;
        for _ in 0..POINTS {
            let x = random_point(r);
            let vp = eval_point(&p, &x, &random_rem(r, p.remainder()));
            let vq = eval_point(&q, &x, &random_rem(r, q.remainder()));
            if !tally.check(contains_at(&out, &x, &exact(&vp, &vq))) {
                return Err(format!("{name}: escape (rel {rel})"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn pz_product_with_cutoff_contains_exact_product() {
    cutoff_suite::<3, 3, 3, Cross>("pz_product_cutoff", &[1e-6, 1e-3, 0.1, 0.5], exact_cross);
}

#[test]
fn pz_product_matmat_with_cutoff_contains_exact_product() {
    // The occupancy's pose chain, at the planner's cutoff and coarser ones.
    cutoff_suite::<9, 9, 9, MatMat>("pz_product_matmat_cutoff", &[1e-4, 1e-2, 0.3], exact_matmat);
}

#[test]
fn pz_product_mat_t_vec_contains_exact_product() {
    let gen = GenOpts { max_monomials: 6, ..GenOpts::default() };
    binary_suite::<9, 3, 3>("pz_product_mat_t_vec", gen, |m, v| product::<9, 3, 3, MatTVec>(m, v), |m, v| {
        let t: [Dy; 9] = std::array::from_fn(|k| m[(k % 3) * 3 + k / 3].clone());
        exact_matvec(&t, v)
    });
}

/// A remainder indeterminate that is not fresh (it occurs in the argument,
/// or `sin_cos` is asked for the same one twice) gets the independent
/// remainder instead, bit for bit, so the enclosure stays sound; a fresh one
/// is still used. Also through `rotation`; and an argument with an unbounded
/// hull gets `[−1, 1]`.
#[test]
fn pz_taylor_remainder_indeterminate_that_is_not_fresh_falls_back_to_independent() {
    let (id, other) = (IndetId::new(IndetKind::Taylor, 300), IndetId::new(IndetKind::Taylor, 301));
    let p = Pz::scalar_linear(0.4, 0.3, IndetId::k(0)).add(&Pz::scalar_linear(0.0, 0.1, id));
    let mut cases = 0;
    for degree in 0..4 {
        let with = |r: RemainderAs| TaylorOptions { degree, remainder: r };
        let independent = with(RemainderAs::Independent);
        // `id` occurs in p.
        assert_eq!(p.sin(&with(RemainderAs::Indeterminate(id))), p.sin(&independent), "degree {degree}: sin with a used id");
        assert_eq!(p.cos(&with(RemainderAs::Indeterminate(id))), p.cos(&independent), "degree {degree}: cos with a used id");
        // The same fresh id asked for twice in one call.
        let (s, c) = p.sin_cos(&with(RemainderAs::Indeterminate(other)), &with(RemainderAs::Indeterminate(other)));
        assert_eq!((s, c), (p.sin(&independent), p.cos(&independent)), "degree {degree}: sin_cos sharing an id");
        let shared = p.rotation([0.0, 0.0, 1.0], &with(RemainderAs::Indeterminate(other)), &with(RemainderAs::Indeterminate(other)));
        assert_eq!(shared, p.rotation([0.0, 0.0, 1.0], &independent, &independent), "degree {degree}: rotation sharing an id");
        // A fresh id alone is kept as an indeterminate.
        let fresh = p.sin(&with(RemainderAs::Indeterminate(other)));
        assert!(fresh.vars().contains(&other) && !p.sin(&independent).vars().contains(&other), "degree {degree}: the fresh id must be used");
        cases += 1;
    }
    assert_eq!(cases, 4);
    // An argument whose own hull is unbounded (an earlier product overflowed
    // into its remainder) takes the fallback `[−1, 1]`.
    let big = Pz::scalar_linear(0.0, 1e300, IndetId::k(1));
    let unbounded = big.mul(&big);
    assert!(!unbounded.to_interval().is_bounded(), "the test needs an unbounded hull: {:?}", unbounded.to_interval());
    for remainder in [RemainderAs::Independent, RemainderAs::Indeterminate(other)] {
        let iv = unbounded.sin(&TaylorOptions { degree: 2, remainder }).to_interval();
        assert!(iv.lo() <= -1.0 && iv.hi() >= 1.0 && iv.is_bounded(), "{remainder:?}: {iv}");
    }
}
