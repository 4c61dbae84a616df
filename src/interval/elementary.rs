//! Rigorous enclosures of `√`, `sin` and `cos`.
//!
//! `sin`/`cos` do not rely on the accuracy of the platform's libm: the argument
//! is reduced by `π/2` with a two-part constant in interval arithmetic, and the
//! reduced sine and cosine are Taylor polynomials evaluated in interval
//! arithmetic plus a Lagrange remainder. Proof: `proofs/interval_sin_cos.md`.

use super::round::*;
use super::Interval;
use crate::error::{Error, Result};

/// First 33 bits of `π/2`, so that `n · PIO2_HI` is exact for `|n| < 2^20`.
const PIO2_HI: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// The float nearest to `π/2 − PIO2_HI`; the true tail is within half an ulp.
const PIO2_TAIL: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
/// Beyond this magnitude the reduction is not attempted and `[-1, 1]` is returned.
const MAX_REDUCIBLE: f64 = 1_048_576.0; // 2^20
/// Taylor terms: with `|r| ≤ 0.786`, the remainders are below `1e-22`.
const TAYLOR_TERMS: u32 = 10;

/// Interval enclosing `π/2`.
pub fn pio2() -> Interval {
    Interval::new(PIO2_HI, PIO2_HI).unwrap() + Interval::from_rounded(down(PIO2_TAIL), up(PIO2_TAIL))
}

/// Interval enclosing `π`.
pub fn pi() -> Interval {
    pio2() * 2.0
}

impl Interval {
    /// `{√x : x ∈ self, x ≥ 0}`.
    ///
    /// # Errors
    /// `Domain` if the whole interval is negative.
    pub fn sqrt(self) -> Result<Interval> {
        if self.hi() < 0.0 {
            return Err(Error::domain(format!("square root of a negative interval {self}")));
        }
        Ok(Interval::from_rounded(sqrt_down(self.lo().max(0.0)), sqrt_up(self.hi())))
    }

    /// `{sin x : x ∈ self}`.
    pub fn sin(self) -> Interval {
        self.sin_cos().0
    }

    /// `{cos x : x ∈ self}` (`cos x = sin(x + π/2)`, critical points shifted).
    pub fn cos(self) -> Interval {
        self.sin_cos().1
    }

    /// `(self.sin(), self.cos())`: both from one evaluation of the sine and
    /// cosine series at each endpoint (rotations need both).
    pub fn sin_cos(self) -> (Interval, Interval) {
        // Any interval wider than 6.3 > 2π covers a whole period; narrower ones
        // are handled exactly by the search for extrema in `periodic_range`.
        if !self.is_bounded() || self.mag() > MAX_REDUCIBLE || self.width() >= 6.3 {
            return (Interval::UNIT, Interval::UNIT);
        }
        let (s_lo, c_lo) = sin_cos_point(self.lo());
        if self.is_point() {
            return (s_lo, c_lo);
        }
        let (s_hi, c_hi) = sin_cos_point(self.hi());
        (periodic_range(self, Interval::ZERO, s_lo.hull(s_hi)), periodic_range(self, pio2(), c_lo.hull(c_hi)))
    }
}

/// Rigorous enclosures of `sin x` and `cos x` at one float `x`.
pub fn sin_cos_point(x: f64) -> (Interval, Interval) {
    if !x.is_finite() || x.abs() > MAX_REDUCIBLE {
        return (Interval::UNIT, Interval::UNIT);
    }
    let n = (x / std::f64::consts::FRAC_PI_2).round();
    let xi = Interval::point(x);
    let r = (xi - Interval::point(n * PIO2_HI)) - Interval::point(n) * Interval::from_rounded(down(PIO2_TAIL), up(PIO2_TAIL));
    // The float series where its error bound holds (always, for a reduced
    // argument); the interval series otherwise.
    let (s, c) = point_series(r).unwrap_or_else(|| {
        let r2 = r.sqr();
        (sin_reduced(r, r2), cos_reduced(r, r2))
    });
    let (s, c) = match (n as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    (clamp_unit(s), clamp_unit(c))
}

fn clamp_unit(v: Interval) -> Interval {
    Interval::from_rounded(v.lo().max(-1.0), v.hi().min(1.0))
}

/// Enclosures of `1/((2k)(2k+1))` and `1/((2k−1)(2k))` for `k = 1..=K`, and
/// upper bounds of `1/(2K+2)!` and `1/(2K+3)!`, computed once by outward division.
struct TaylorConstants {
    sin_steps: [Interval; TAYLOR_TERMS as usize + 1],
    cos_steps: [Interval; TAYLOR_TERMS as usize + 1],
    inv_fact_cos: f64,
    inv_fact_sin: f64,
}

fn constants() -> &'static TaylorConstants {
    static C: std::sync::OnceLock<TaylorConstants> = std::sync::OnceLock::new();
    C.get_or_init(|| {
        let recip = |d: f64| Interval::ONE / Interval::point(d);
        let inv_fact = |p: u32| (1..=p).fold(1.0, |acc, i| div_up(acc, i as f64));
        TaylorConstants {
            sin_steps: std::array::from_fn(|k| if k == 0 { Interval::ONE } else { recip((2 * k) as f64 * (2 * k + 1) as f64) }),
            cos_steps: std::array::from_fn(|k| if k == 0 { Interval::ONE } else { recip((2 * k - 1) as f64 * (2 * k) as f64) }),
            inv_fact_cos: inv_fact(2 * TAYLOR_TERMS + 2),
            inv_fact_sin: inv_fact(2 * TAYLOR_TERMS + 3),
        }
    })
}

/// Largest `|r̂|` for which [`point_series`] uses its float series.
const POINT_SERIES_RADIUS: f64 = 0.79;

/// The float Taylor coefficients of the reduced series and the constant
/// parts of their error bounds (`proofs/interval_sin_cos.md`, "Float series"),
/// formed once with outward rounding.
struct PointSeries {
    /// `ŝ_k ≈ (−1)^k/(2k+1)!` and `ĉ_k ≈ (−1)^k/(2k)!`, `k = 0..=K`.
    sin: [f64; TAYLOR_TERMS as usize + 1],
    cos: [f64; TAYLOR_TERMS as usize + 1],
    /// `|Ŝ(ŷ) r̂ − sin r̂|`-part per unit `|r̂|`, and the absolute `|Ĉ(ŷ) − cos r̂|` part.
    sin_per_r: f64,
    cos_abs: f64,
    /// An upper bound of every point enclosure's excess over the true value
    /// beyond the reduced argument's width (for `periodic_range`).
    excess: f64,
}

fn point_series_constants() -> &'static PointSeries {
    static C: std::sync::OnceLock<PointSeries> = std::sync::OnceLock::new();
    C.get_or_init(|| {
        const N: usize = TAYLOR_TERMS as usize + 1;
        // Enclosures of 1/(2k+1)! and 1/(2k)! by exact small divisors.
        let mut sin_iv = [Interval::ONE; N];
        let mut cos_iv = [Interval::ONE; N];
        for k in 1..N {
            sin_iv[k] = sin_iv[k - 1] / Interval::point(((2 * k) * (2 * k + 1)) as f64);
            cos_iv[k] = cos_iv[k - 1] / Interval::point(((2 * k - 1) * (2 * k)) as f64);
        }
        let sign = |k: usize| if k % 2 == 0 { 1.0 } else { -1.0 };
        let sin: [f64; N] = std::array::from_fn(|k| sign(k) * sin_iv[k].lo());
        let cos: [f64; N] = std::array::from_fn(|k| sign(k) * cos_iv[k].lo());
        let y_max = add_up(mul_up(POINT_SERIES_RADIUS, POINT_SERIES_RADIUS), UNDERFLOW_UNIT);
        let y_err = add_up(mul_up(UNIT_ROUNDOFF, y_max), UNDERFLOW_UNIT);
        // Σ|coefficient| Y^k, Σ k|coefficient| Y^(k−1) and Σ (coefficient widths), rounded up.
        let sums = |iv: &[Interval; N]| {
            let (mut a, mut d, mut w, mut pow, mut pow_prev) = (0.0, 0.0, 0.0, 1.0, 0.0);
            for (k, c) in iv.iter().enumerate() {
                a = add_up(a, mul_up(c.hi(), pow));
                d = add_up(d, mul_up(mul_up(k as f64, c.hi()), pow_prev));
                w = add_up(w, sub_up(c.hi(), c.lo()));
                pow_prev = pow;
                pow = mul_up(pow, y_max);
            }
            (a, d, w)
        };
        let series_error = |iv: &[Interval; N]| {
            let (a, d, w) = sums(iv);
            // Horner (2K roundings per path, 2K products that may underflow),
            // coefficients, and the rounding of ŷ = fl(r̂²).
            let horner = add_up(mul_up(gamma_up(2 * TAYLOR_TERMS as usize), a), underflow_up(2 * TAYLOR_TERMS as usize));
            (a, add_up(add_up(horner, w), mul_up(d, y_err)))
        };
        let (a_sin, e_sin) = series_error(&sin_iv);
        let (_, e_cos) = series_error(&cos_iv);
        let c = constants();
        let r_pow = |p: u32| Interval::point(POINT_SERIES_RADIUS).powi(p).hi();
        // Lagrange remainders at the largest |r̂|: R^(2K+2)/(2K+3)! per unit
        // |r̂| for sin, R^(2K+2)/(2K+2)! for cos.
        let trunc_sin = mul_up(r_pow(2 * TAYLOR_TERMS + 2), c.inv_fact_sin);
        let trunc_cos = mul_up(r_pow(2 * TAYLOR_TERMS + 2), c.inv_fact_cos);
        // The final product r̂ · Ŝ: u |Ŝ| per unit |r̂|, |Ŝ| ≤ A_S + E_S.
        let sin_per_r = add_up(add_up(e_sin, mul_up(UNIT_ROUNDOFF, add_up(a_sin, e_sin))), trunc_sin);
        let cos_abs = add_up(e_cos, trunc_cos);
        let excess = add_up(mul_up(POINT_SERIES_RADIUS, sin_per_r), UNDERFLOW_UNIT).max(cos_abs);
        PointSeries { sin, cos, sin_per_r, cos_abs, excess }
    })
}

/// `(sin ρ, cos ρ)` enclosed for every `ρ ∈ r` by float Horner evaluation at
/// `r̂ = r.lo` plus a bound on its error, the Taylor remainder and `width r`;
/// `None` if `|r̂| > POINT_SERIES_RADIUS`. Proof: `proofs/interval_sin_cos.md`.
fn point_series(r: Interval) -> Option<(Interval, Interval)> {
    let k = point_series_constants();
    let x = r.lo();
    if !(x.abs() <= POINT_SERIES_RADIUS) || !r.hi().is_finite() {
        return None;
    }
    let y = x * x;
    let horner = |c: &[f64]| c.iter().rev().skip(1).fold(c[c.len() - 1], |acc, &ck| acc * y + ck);
    let s_val = x * horner(&k.sin);
    let c_val = horner(&k.cos);
    let width = sub_up(r.hi(), r.lo());
    let e_sin = add_up(add_up(mul_up(x.abs(), k.sin_per_r), UNDERFLOW_UNIT), width);
    let e_cos = add_up(k.cos_abs, width);
    Some((Interval::from_rounded(sub_down(s_val, e_sin), add_up(s_val, e_sin)), Interval::from_rounded(sub_down(c_val, e_cos), add_up(c_val, e_cos))))
}

/// `sin r` for a narrow `r` with `|r| ≤ π/4 + ε`: nested Taylor polynomial
/// `r(1 − r²/(2·3)(1 − r²/(4·5)(…)))` plus the remainder `|r|^(2K+3)/(2K+3)!`;
/// `r2 = r.sqr()`, formed once for both series.
fn sin_reduced(r: Interval, r2: Interval) -> Interval {
    let c = constants();
    let mut s = Interval::ONE;
    for k in (1..=TAYLOR_TERMS as usize).rev() {
        s = Interval::ONE - r2 * s * c.sin_steps[k];
    }
    r * s + symmetric(lagrange_bound(r.mag(), 2 * TAYLOR_TERMS + 3, c.inv_fact_sin))
}

/// `cos r`: `1 − r²/(1·2)(1 − r²/(3·4)(…))` plus `|r|^(2K+2)/(2K+2)!`.
fn cos_reduced(r: Interval, r2: Interval) -> Interval {
    let c = constants();
    let mut s = Interval::ONE;
    for k in (1..=TAYLOR_TERMS as usize).rev() {
        s = Interval::ONE - r2 * s * c.cos_steps[k];
    }
    s + symmetric(lagrange_bound(r.mag(), 2 * TAYLOR_TERMS + 2, c.inv_fact_cos))
}

/// Upper bound of `m^p / p!` given an upper bound of `1/p!`.
fn lagrange_bound(m: f64, p: u32, inv_fact_up: f64) -> f64 {
    mul_up(Interval::point(m).powi(p).hi(), inv_fact_up)
}

fn symmetric(b: f64) -> Interval {
    Interval::from_rounded(-b, b)
}

/// Range of a `2π`-periodic function shaped like `sin(x + shift)` over a
/// bounded, non-point `x` narrower than `2π` within the reducible range,
/// given `ends`, the hull of its enclosures at both endpoints: that hull,
/// plus `1` if a maximum `π/2 − shift + 2πm` may lie inside, plus `−1` if a
/// minimum `−π/2 − shift + 2πm` may.
fn periodic_range(x: Interval, shift: Interval, ends: Interval) -> Interval {
    let mut out = ends;
    let tau = pi() * 2.0;
    let may_contain = |peak: Interval| {
        // Is there an integer m with x.lo ≤ peak + 2πm ≤ x.hi for some value of
        // the uncertain constants? Enclose (x − peak)/2π and look for an integer.
        let a = (Interval::point(x.lo()) - peak) / tau;
        let b = (Interval::point(x.hi()) - peak) / tau;
        a.lo().ceil() <= b.hi()
    };
    if may_contain(pio2() - shift) {
        out = out.hull(Interval::ONE);
    }
    if may_contain(-pio2() - shift) {
        out = out.hull(-Interval::ONE);
    }
    // Widen by a bound on any point enclosure's width, so that the enclosure
    // of an interval contains the enclosure of each of its points (inclusion
    // isotonicity of the computed function, not only of the real one): a
    // point enclosure is wider than the true value by at most the reduced
    // argument's width (a few ulps of |x|) plus the Taylor and evaluation
    // rounding (below 1e-15 for the interval series; for the float series,
    // whose enclosure is centred on a value that is itself off by up to its
    // bound, twice that width and excess: 16 ulps and `4 · excess` cover it).
    let slack = add_up(16.0 * (x.mag().next_up() - x.mag()), add_up(1e-15, mul_up(4.0, point_series_constants().excess)));
    clamp_unit(out + Interval::new(-slack, slack).unwrap())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The float series is what `sin_cos_point` uses: every reduced argument
    /// of a reducible float is within its radius, and its error bound is a
    /// few ulps (the containment itself is `tests/interval_soundness.rs`).
    #[test]
    fn reduced_arguments_take_the_float_series() {
        let k = point_series_constants();
        assert!(k.excess > 0.0 && k.excess < 4e-15, "excess {:e}", k.excess);
        assert!(k.cos_abs < 4e-15 && k.sin_per_r < 4e-15, "{:e} {:e}", k.cos_abs, k.sin_per_r);
        let mut next = crate::test_rng::xorshift64(0x5eed_51c0);
        let mut checked = 0;
        for i in 0..20_000 {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let x = match i % 3 {
                0 => (u - 0.5) * 2.0 * MAX_REDUCIBLE,
                1 => std::f64::consts::FRAC_PI_4 * (2.0 * ((u - 0.5) * 2e5).round() + 1.0),
                _ => (u - 0.5) * 20.0,
            };
            let n = (x / std::f64::consts::FRAC_PI_2).round();
            let r = (Interval::point(x) - Interval::point(n * PIO2_HI)) - Interval::point(n) * Interval::from_rounded(down(PIO2_TAIL), up(PIO2_TAIL));
            let (s, c) = point_series(r).unwrap_or_else(|| panic!("x = {x}: reduced {r} outside the float series"));
            // Against the interval series at the same reduced argument: both
            // enclose the same values, so they overlap, and the float one is
            // never much wider.
            let r2 = r.sqr();
            let (si, ci) = (sin_reduced(r, r2), cos_reduced(r, r2));
            assert!(s.lo() <= si.hi() && si.lo() <= s.hi() && c.lo() <= ci.hi() && ci.lo() <= c.hi(), "x = {x}: {s} {si} {c} {ci}");
            assert!(s.width() < 1e-14 && c.width() < 1e-14, "x = {x}: {s} {c}");
            checked += 1;
        }
        assert_eq!(checked, 20_000);
    }
}
