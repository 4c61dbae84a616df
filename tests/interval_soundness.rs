//! Soundness of interval arithmetic: random intervals (tiny, huge, zero-
//! crossing, degenerate), sampled members (ends and interior), the exact
//! result computed in dyadic arithmetic (or, for sin/cos, in directed fixed
//! point at 2^-320), containment asserted. Each suite counts its samples.

mod common;

use common::exact::{sin_cos, Dy};
use common::*;
use num_bigint::BigInt;
use rand::Rng;
use waitr::interval::{pi, pio2, sin_cos_point, IMat3, IVec3, Interval};

const MIN: usize = 10_000;

fn random_interval(r: &mut impl Rng) -> Interval {
    match r.gen_range(0..10) {
        0 => Interval::point(wild(r)),
        1 => {
            let a = wild(r).abs();
            Interval::new(-a, wild(r).abs()).unwrap()
        }
        _ => {
            let (a, b) = (wild(r), wild(r));
            Interval::new(a.min(b), a.max(b)).unwrap()
        }
    }
}

/// A member of the interval: an end or an interior float.
fn member(r: &mut impl Rng, iv: Interval) -> f64 {
    match r.gen_range(0..4) {
        0 => iv.lo(),
        1 => iv.hi(),
        _ => {
            let t: f64 = r.gen_range(0.0..=1.0);
            let x = iv.lo() + t * (iv.hi() - iv.lo());
            if x.is_finite() { x.clamp(iv.lo(), iv.hi()) } else { iv.lo() }
        }
    }
}

fn in_interval(v: &Dy, iv: Interval) -> bool {
    let lo_ok = iv.lo() == f64::NEG_INFINITY || Dy::from_f64(iv.lo()).le(v);
    let hi_ok = iv.hi() == f64::INFINITY || v.le(&Dy::from_f64(iv.hi()));
    lo_ok && hi_ok
}

fn binary_suite(name: &'static str, op: impl Fn(Interval, Interval) -> Interval, exact: impl Fn(&Dy, &Dy, Interval) -> bool) {
    let tally = Tally::new(name);
    run_cases((MIN / 16) as u32 + 8, |r| {
        let (x, y) = (random_interval(r), random_interval(r));
        let z = op(x, y);
        for _ in 0..16 {
            let (a, b) = (member(r, x), member(r, y));
            if !tally.check(exact(&Dy::from_f64(a), &Dy::from_f64(b), z)) {
                return Err(format!("{name}: {a:e} ∘ {b:e} escapes {z} ({x} ∘ {y})"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn interval_rounding_add_contains_exact_sum() {
    binary_suite("interval_add", |x, y| x + y, |a, b, z| in_interval(&a.add(b), z));
}

#[test]
fn interval_rounding_sub_contains_exact_difference() {
    binary_suite("interval_sub", |x, y| x - y, |a, b, z| in_interval(&a.sub(b), z));
}

#[test]
fn interval_rounding_mul_contains_exact_product() {
    binary_suite("interval_mul", |x, y| x * y, |a, b, z| in_interval(&a.mul(b), z));
}

#[test]
fn interval_rounding_div_contains_exact_quotient() {
    // a / b ∈ [lo, hi]  ⇔  lo·b ≤ a ≤ hi·b for b > 0 (reversed for b < 0).
    binary_suite("interval_div", |x, y| x / y, |a, b, z| {
        if b.signum() == 0 {
            return z == Interval::ENTIRE;
        }
        let lo_ok = z.lo() == f64::NEG_INFINITY || {
            let l = Dy::from_f64(z.lo()).mul(b);
            if b.signum() > 0 { l.le(a) } else { a.le(&l) }
        };
        let hi_ok = z.hi() == f64::INFINITY || {
            let h = Dy::from_f64(z.hi()).mul(b);
            if b.signum() > 0 { a.le(&h) } else { h.le(a) }
        };
        lo_ok && hi_ok
    });
}

#[test]
fn interval_rounding_div_by_zero_interval_is_entire_or_error() {
    let x = Interval::new(1.0, 2.0).unwrap();
    let z = Interval::new(-1.0, 3.0).unwrap();
    assert_eq!(x / z, Interval::ENTIRE);
    assert_eq!(x / Interval::ZERO, Interval::ENTIRE);
    assert!(x.checked_div(z).is_err());
    assert!(x.checked_div(Interval::new(0.5, 1.0).unwrap()).is_ok());
}

#[test]
fn interval_rounding_sqr_and_powi_contain_exact_powers() {
    let tally = Tally::new("interval_powi");
    run_cases((MIN / 16) as u32 + 8, |r| {
        let x = random_interval(r);
        let n = r.gen_range(0..=7u32);
        let (p, s) = (x.powi(n), x.sqr());
        for _ in 0..16 {
            let a = Dy::from_f64(member(r, x));
            let ok = in_interval(&a.powi(n), p) && in_interval(&a.mul(&a), s);
            if !tally.check(ok) {
                return Err(format!("powi escape: {x} ^ {n} = {p}"));
            }
        }
        if s.lo() < 0.0 {
            return Err(format!("square of {x} has a negative end {s}"));
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn interval_rounding_sqrt_contains_exact_root() {
    // √a ∈ [lo, hi]  ⇔  lo² ≤ a ≤ hi² (lo, hi ≥ 0).
    let tally = Tally::new("interval_sqrt");
    run_cases((MIN / 16) as u32 + 8, |r| {
        let x = random_interval(r).abs();
        let s = x.sqrt().map_err(|e| e.to_string())?;
        if s.lo() < 0.0 {
            return Err("negative lower end of a square root".into());
        }
        for _ in 0..16 {
            let a = Dy::from_f64(member(r, x));
            let (l, h) = (Dy::from_f64(s.lo()), Dy::from_f64(s.hi()));
            if !tally.check(l.mul(&l).le(&a) && (s.hi() == f64::INFINITY || a.le(&h.mul(&h)))) {
                return Err(format!("sqrt escape: √{x} = {s}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
    assert!(Interval::new(-2.0, -1.0).unwrap().sqrt().is_err());
    assert_eq!(Interval::new(-1.0, 4.0).unwrap().sqrt().unwrap().lo(), 0.0);
}

fn fix_in_interval(f: &common::exact::Fix, iv: Interval) -> bool {
    Dy::from_f64(iv.lo()).le(&f.lo_dy()) && f.hi_dy().le(&Dy::from_f64(iv.hi()))
}

#[test]
fn interval_sin_cos_points_contain_true_values() {
    let tally = Tally::new("interval_sin_cos_point");
    run_cases((MIN / 16) as u32 + 8, |r| {
        for _ in 0..16 {
            let x = match r.gen_range(0..8) {
                0 => r.gen_range(-1e-8..1e-8),
                1 => r.gen_range(-60.0..60.0),
                2 => std::f64::consts::FRAC_PI_2 * r.gen_range(-20..20) as f64,
                // Subnormal and tiny arguments (underflow in the float series).
                3 => f64::from_bits(r.gen_range(0..1u64 << 54)) * if r.gen_bool(0.5) { 1.0 } else { -1.0 },
                // Odd multiples of π/4: the largest reduced arguments.
                4 => std::f64::consts::FRAC_PI_4 * (2 * r.gen_range(-20..20) + 1) as f64 + r.gen_range(-1e-9..1e-9),
                _ => r.gen_range(-7.0..7.0),
            };
            let (s, c) = sin_cos_point(x);
            let contained = if x.abs() < 1e-20 {
                // Below the oracle's 2^-320 resolution: sin x lies between x
                // and the float next to it toward 0 (|x|³/6 is far below an
                // ulp of x), cos x between 1 and the float below it.
                let toward_zero = if x > 0.0 { x.next_down() } else if x < 0.0 { x.next_up() } else { 0.0 };
                s.contains(x) && s.contains(toward_zero) && c.contains(1.0) && c.contains(1f64.next_down())
            } else {
                let (es, ec) = sin_cos(&Dy::from_f64(x));
                fix_in_interval(&es, s) && fix_in_interval(&ec, c)
            };
            if !tally.check(contained) {
                return Err(format!("sin/cos escape at {x:e}: sin {s}, cos {c}"));
            }
            if s.width() > 1e-14 || c.width() > 1e-14 {
                return Err(format!("sin/cos enclosure at {x} too wide: {s} {c}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn interval_sin_cos_ranges_contain_every_member() {
    let tally = Tally::new("interval_sin_cos_range");
    run_cases((MIN / 16) as u32 + 8, |r| {
        let a = r.gen_range(-12.0..12.0);
        let w = [0.0, 1e-6, 0.3, 1.5, 3.2, 6.2, 6.4][r.gen_range(0..7)];
        let x = Interval::new(a, a + w).unwrap();
        let (s, c) = (x.sin(), x.cos());
        for _ in 0..16 {
            let m = member(r, x);
            let (es, ec) = sin_cos(&Dy::from_f64(m));
            if !tally.check(fix_in_interval(&es, s) && fix_in_interval(&ec, c)) {
                return Err(format!("sin/cos range escape at {m} in {x}: {s} {c}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
    // Extremes are included exactly where they occur.
    let x = Interval::new(1.0, 2.0).unwrap(); // contains π/2
    assert_eq!(x.sin().hi(), 1.0);
    assert!(x.sin().lo() < 0.85 && x.sin().lo() > 0.84);
    assert_eq!(Interval::new(-0.5, 0.5).unwrap().cos().hi(), 1.0);
    assert_eq!(Interval::ENTIRE.sin(), Interval::UNIT);
    assert_eq!(Interval::new(0.0, 7.0).unwrap().cos(), Interval::UNIT);
}

#[test]
fn interval_pi_constants_enclose_pi() {
    // π/2 to 60 decimals; truncation error 1e-60 is far below an ulp.
    let digits = "1570796326794896619231321691639751442098584699687552910487472";
    let n = Dy::from_big(digits.parse::<BigInt>().unwrap());
    let n_plus = n.add(&Dy::from_int(1));
    let scale = Dy::from_big(BigInt::from(10u32).pow(60));
    let (lo, hi) = (Dy::from_f64(pio2().lo()).mul(&scale), Dy::from_f64(pio2().hi()).mul(&scale));
    assert!(lo.le(&n) && n_plus.le(&hi), "pio2() = {} misses π/2", pio2());
    let (lo, hi) = (Dy::from_f64(pi().lo()).mul(&scale), Dy::from_f64(pi().hi()).mul(&scale));
    let two_n = n.mul(&Dy::from_int(2));
    assert!(lo.le(&two_n) && two_n.add(&Dy::from_int(2)).le(&hi), "pi() misses π");
}

#[test]
fn interval_sin_cos_oracle_agrees_with_libm() {
    // The test oracle itself: sin² + cos² = 1 and agreement with libm to 1e-15.
    let mut r = rng(3);
    for _ in 0..200 {
        let x: f64 = r.gen_range(-30.0..30.0);
        let (s, c) = sin_cos(&Dy::from_f64(x));
        let (sa, ca) = (s.lo_dy().approx(), c.lo_dy().approx());
        assert!((sa - x.sin()).abs() < 1e-14 && (ca - x.cos()).abs() < 1e-14, "oracle disagrees at {x}");
        assert!((sa * sa + ca * ca - 1.0).abs() < 1e-14);
    }
}

#[test]
fn interval_bad_input_is_refused_or_documented() {
    assert!(Interval::new(f64::NAN, 1.0).is_err());
    assert!(Interval::new(0.0, f64::NAN).is_err());
    assert!(Interval::new(2.0, 1.0).is_err(), "empty interval must be an error");
    assert!(Interval::new(f64::INFINITY, f64::INFINITY).is_err());
    assert!(Interval::new(f64::NEG_INFINITY, f64::NEG_INFINITY).is_err());
    // Unbounded intervals are legal and propagate soundly.
    let half = Interval::new(0.0, f64::INFINITY).unwrap();
    assert_eq!((half * Interval::ZERO), Interval::ZERO, "0·∞ is 0 by convention");
    let s = half + Interval::new(f64::NEG_INFINITY, 0.0).unwrap();
    assert_eq!(s, Interval::ENTIRE);
    // Overflow rounds outward to infinity, never to a finite wrong bound.
    let big = Interval::point(f64::MAX);
    let p = big * big;
    assert_eq!(p.hi(), f64::INFINITY);
    assert!(p.lo() <= f64::MAX && p.lo() > 0.0);
    assert!(std::panic::catch_unwind(|| Interval::point(f64::NAN)).is_err());
    let a = Interval::new(0.0, 1.0).unwrap();
    let b = Interval::new(2.0, 3.0).unwrap();
    assert_eq!(a.intersection(b), None);
    assert_eq!(a.hull(b), Interval::new(0.0, 3.0).unwrap());
    assert_eq!(a.intersection(Interval::new(0.5, 4.0).unwrap()), Some(Interval::new(0.5, 1.0).unwrap()));
}

#[test]
fn interval_mid_rad_enclose_the_interval() {
    let tally = Tally::new("interval_mid_rad");
    run_cases((MIN / 16) as u32 + 8, |r| {
        let x = random_interval(r);
        let (m, rad) = (Dy::from_f64(x.mid()), Dy::from_f64(x.rad()));
        for _ in 0..16 {
            let a = Dy::from_f64(member(r, x));
            if !tally.check(a.sub(&m).abs().le(&rad) && x.contains(x.mid())) {
                return Err(format!("mid/rad of {x} miss a member"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

fn random_ivec(r: &mut impl Rng) -> IVec3 {
    IVec3(std::array::from_fn(|_| random_interval(r)))
}

fn random_imat(r: &mut impl Rng) -> IMat3 {
    IMat3(std::array::from_fn(|_| std::array::from_fn(|_| random_interval(r))))
}

#[test]
fn interval_linalg_products_contain_exact_products() {
    let tally = Tally::new("interval_linalg");
    run_cases((MIN / 8) as u32 + 8, |r| {
        let (a, b) = (random_imat(r), random_imat(r));
        let (u, v) = (random_ivec(r), random_ivec(r));
        let (ab, av, uv, ucv, at) = (a * b, a * v, u.dot(v), u.cross(v), a.transpose());
        let sk = IMat3::skew(u) * v;
        for _ in 0..8 {
            let am: [Dy; 9] = std::array::from_fn(|k| Dy::from_f64(member(r, a.0[k / 3][k % 3])));
            let bm: [Dy; 9] = std::array::from_fn(|k| Dy::from_f64(member(r, b.0[k / 3][k % 3])));
            let uu: [Dy; 3] = std::array::from_fn(|k| Dy::from_f64(member(r, u.0[k])));
            let vv: [Dy; 3] = std::array::from_fn(|k| Dy::from_f64(member(r, v.0[k])));
            let pab = exact_matmat(&am, &bm);
            let pav = exact_matvec(&am, &vv);
            let pdot = exact_dot(&uu, &vv);
            let pcross = exact_cross(&uu, &vv);
            let mut ok = (0..9).all(|k| in_interval(&pab[k], ab.0[k / 3][k % 3]) && in_interval(&am[k], at.0[k % 3][k / 3]));
            ok &= (0..3).all(|k| in_interval(&pav[k], av.0[k]) && in_interval(&pcross[k], ucv.0[k]) && in_interval(&pcross[k], sk.0[k]));
            ok &= in_interval(&pdot[0], uv);
            if !tally.check(ok) {
                return Err("interval linear algebra escape".into());
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn interval_sin_cos_are_inclusion_isotone() {
    // The enclosure of an interval contains the enclosure of each of its points.
    let tally = Tally::new("interval_sin_cos_isotone");
    run_cases((MIN / 16) as u32 + 8, |r| {
        let a = r.gen_range(-1000.0..1000.0);
        let w = [0.0, 1e-12, 1e-6, 0.3, 2.0][r.gen_range(0..5)];
        let x = Interval::new(a, a + w).unwrap();
        let (s, c) = (x.sin(), x.cos());
        for _ in 0..16 {
            let m = member(r, x);
            let (ps, pc) = sin_cos_point(m);
            if !tally.check(s.contains_interval(ps) && c.contains_interval(pc)) {
                return Err(format!("point {m} of {x}: {ps} ⊄ {s} or {pc} ⊄ {c}"));
            }
        }
        Ok(())
    });
    tally.finish(MIN);
}

#[test]
fn interval_mat_transpose_vec_equals_transpose_then_product_bit_for_bit() {
    // `t_mul_vec` skips forming the transpose; it must give the same ends.
    let mut r = rng(0x7a11);
    let mut checked = 0;
    for _ in 0..20_000 {
        let m = IMat3(std::array::from_fn(|_| std::array::from_fn(|_| random_interval(&mut r))));
        let v = IVec3(std::array::from_fn(|_| random_interval(&mut r)));
        let (a, b) = (m.t_mul_vec(v), m.transpose().mul_vec(v));
        let bits = |x: IVec3| x.0.map(|i| (i.lo().to_bits(), i.hi().to_bits()));
        assert_eq!(bits(a), bits(b), "m = {m:?}, v = {v:?}");
        checked += 1;
    }
    assert_eq!(checked, 20_000);
}

/// A sub-interval of `iv`: a point of it, or the hull of two of its members.
fn sub_interval(r: &mut impl Rng, iv: Interval) -> Interval {
    let (a, b) = (member(r, iv), member(r, iv));
    if r.gen_bool(0.3) { Interval::point(a) } else { Interval::new(a.min(b), a.max(b)).unwrap() }
}

/// Premise (M4) of `proofs/control_mismatch.md` for the single operations:
/// for `X ⊆ X'` and `Y ⊆ Y'`, `X ∘ Y ⊆ X' ∘ Y'` for `+ − ×`, `sqr`, scaling,
/// and the vector and matrix products the RNEA composes. The one exception
/// the proof names, residual (U), is a product whose exact value underflows
/// below `2⁻¹⁰⁷⁵`, where the outward step away from an exact zero moves an
/// end by `2⁻¹⁰⁷⁴`; every failure must be of that kind, and none may occur
/// for magnitudes above `10⁻¹⁵⁰`.
#[test]
fn interval_arithmetic_is_inclusion_isotone() {
    let tally = Tally::new("interval_isotone");
    let mut r = rng(0x150);
    let (mut residual, mut ops) = (0u64, 0u64);
    // Within one step of 2^-1074 of the wider result: the residual (U).
    let near = |inner: Interval, outer: Interval| inner.lo() >= outer.lo() - f64::from_bits(1) && inner.hi() <= outer.hi() + f64::from_bits(1);
    let mut check = |inner: Interval, outer: Interval, what: &str, tiny: bool, residual: &mut u64| {
        ops += 1;
        let ok = outer.contains_interval(inner);
        if !ok && tiny && near(inner, outer) {
            *residual += 1;
            return;
        }
        assert!(tally.check(ok), "{what}: {inner} ⊄ {outer}");
    };
    for _ in 0..20_000 {
        let (xo, yo) = (random_interval(&mut r), random_interval(&mut r));
        let (x, y) = (sub_interval(&mut r, xo), sub_interval(&mut r, yo));
        let tiny = xo.mag() * yo.mag() < 1e-150 || [xo.lo(), xo.hi(), yo.lo(), yo.hi()].iter().any(|v| *v != 0.0 && v.abs() < 1e-150);
        check(x + y, xo + yo, "sum", false, &mut residual);
        check(x - y, xo - yo, "difference", false, &mut residual);
        check(x * y, xo * yo, "product", tiny, &mut residual);
        check(x.sqr(), xo.sqr(), "square", tiny, &mut residual);
        let c = wild(&mut r);
        let tiny_c = tiny || (c != 0.0 && c.abs() < 1e-150) || xo.mag() * c.abs() < 1e-150;
        check(x.scale(c), xo.scale(c), "scaling", tiny_c, &mut residual);
    }
    for _ in 0..5_000 {
        let mo = IMat3(std::array::from_fn(|_| std::array::from_fn(|_| random_interval(&mut r))));
        let (vo, wo) = (IVec3(std::array::from_fn(|_| random_interval(&mut r))), IVec3(std::array::from_fn(|_| random_interval(&mut r))));
        let m = IMat3(std::array::from_fn(|i| std::array::from_fn(|j| sub_interval(&mut r, mo.0[i][j]))));
        let (v, w) = (IVec3(std::array::from_fn(|i| sub_interval(&mut r, vo.0[i]))), IVec3(std::array::from_fn(|i| sub_interval(&mut r, wo.0[i]))));
        let tiny = mo.0.iter().flatten().chain(vo.0.iter()).chain(wo.0.iter()).any(|iv| [iv.lo(), iv.hi()].iter().any(|e| *e != 0.0 && e.abs() < 1e-150));
        // Sums of tiny products: allow the residual's step in each term.
        for (a, b) in m.mul_vec(v).0.iter().zip(mo.mul_vec(vo).0) {
            check(*a, b, "matrix-vector product", tiny, &mut residual);
        }
        for (a, b) in v.cross(w).0.iter().zip(vo.cross(wo).0) {
            check(*a, b, "cross product", tiny, &mut residual);
        }
    }
    // The residual itself, made on purpose: [0, 1e-300]·[1e-300, 2e-300] has
    // the exact lower end 0, its sub-interval [1e-301, 1e-300]·[..] a lower
    // end that underflows and steps to −2^-1074.
    let (xo, yo) = (Interval::new(0.0, 1e-300).unwrap(), Interval::new(1e-300, 2e-300).unwrap());
    let made = residual;
    check(Interval::new(1e-301, 1e-300).unwrap() * yo, xo * yo, "product", true, &mut residual);
    assert_eq!(residual, made + 1, "the residual (U) case was not recognised as one");
    tally.finish(100_000 + 30_000);
    eprintln!("interval isotonicity: {ops} operations compared, {residual} residual (U) cases (tiny magnitudes, one step of 2^-1074; one made on purpose)");
}
