//! The one place where floating-point rounding direction is decided.
//!
//! The hardware rounds to nearest. IEEE-754 guarantees that `+ − × ÷ √` are
//! correctly rounded, so the exact result lies within one ulp of the computed
//! one: stepping one float down (`next_down`) or up (`next_up`) gives a sound
//! lower or upper bound. Every function here carries its direction in its name;
//! nothing else in the crate may round a bound by any other means.
//!
//! Conventions: inputs are not NaN (callers check); an exact result is still
//! widened by one ulp (cheap and simple, never wrong). Overflow rounds to
//! `±inf` on the outward side and to `±f64::MAX` on the inward side, which is
//! sound. Proof: `proofs/interval_rounding.md`.

/// Unit roundoff of binary64 round-to-nearest, `u = 2^-53`.
pub const UNIT_ROUNDOFF: f64 = 1.0 / 9_007_199_254_740_992.0;

/// Smallest positive subnormal, `2^-1074`; bounds the absolute error that
/// underflow can add to one multiplication (the true bound is half of it).
pub const UNDERFLOW_UNIT: f64 = f64::from_bits(1);

/// The float after `x` toward `+∞`, exactly `f64::next_up` (the same value
/// for every input, NaN kept NaN) but with selects instead of branches: the
/// standard version branches on the sign, which interval arithmetic on
/// mixed-sign data cannot predict (it made rounding most of the cost of an
/// interval RNEA).
#[inline(always)]
fn step_up(x: f64) -> f64 {
    let b = x.to_bits();
    // +1 on the bits of a positive number, −1 on those of a negative one.
    let stepped = b.wrapping_add(1).wrapping_sub((b >> 63) << 1);
    let r = if b << 1 == 0 { 1 } else { stepped };
    f64::from_bits(if x.is_nan() || x == f64::INFINITY { b } else { r })
}

/// The float after `x` toward `−∞`, exactly `f64::next_down` (see [`step_up`]).
#[inline(always)]
fn step_down(x: f64) -> f64 {
    let b = x.to_bits();
    let stepped = b.wrapping_sub(1).wrapping_add((b >> 63) << 1);
    let r = if b << 1 == 0 { 0x8000_0000_0000_0001 } else { stepped };
    f64::from_bits(if x.is_nan() || x == f64::NEG_INFINITY { b } else { r })
}

/// [`step_up`] for `x ≥ 0` (including `−0`): there the float after `x` is
/// the next bit pattern of `|x|`, so one mask, one add and one compare do
/// (`±∞` and NaN are kept). Bit for bit `f64::next_up` on `x ≥ −0`; on a
/// negative `x` it gives `next_up(|x|) > x`, still an upper bound, only loose.
/// The compare is of floats (`|x| < ∞`, false for NaN), not of the bits:
/// baseline x86-64 has no 64-bit integer compare in its vector unit, so
/// only this form runs in vector lanes when a loop of sums is vectorised.
#[inline(always)]
fn step_up_nonneg(x: f64) -> f64 {
    let a = x.abs();
    if a < f64::INFINITY {
        f64::from_bits(a.to_bits() + 1)
    } else {
        x
    }
}

#[inline]
pub fn down(x: f64) -> f64 {
    step_down(x)
}

#[inline]
pub fn up(x: f64) -> f64 {
    step_up(x)
}

#[inline]
pub fn add_down(a: f64, b: f64) -> f64 {
    step_down(a + b)
}

#[inline]
pub fn add_up(a: f64, b: f64) -> f64 {
    step_up(a + b)
}

/// Upper bound of `a + b` for magnitudes `a, b ≥ 0`: bit for bit
/// [`add_up`] there, and cheaper (sums of magnitudes are most of the
/// rounding in set arithmetic). Any other input still gets an upper bound.
#[inline]
pub fn add_up_nonneg(a: f64, b: f64) -> f64 {
    debug_assert!(!(a < 0.0 || b < 0.0), "add_up_nonneg({a}, {b})");
    step_up_nonneg(a + b)
}

/// Upper bound of `a·b` for magnitudes `a, b ≥ 0`: bit for bit [`mul_up`]
/// there (a zero factor gives exactly 0). Any other input: as [`mul_up`]
/// when the product is `≥ 0`, otherwise still an upper bound.
#[inline]
pub fn mul_up_nonneg(a: f64, b: f64) -> f64 {
    debug_assert!(!(a < 0.0 || b < 0.0), "mul_up_nonneg({a}, {b})");
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        step_up_nonneg(a * b)
    }
}

#[inline]
pub fn sub_down(a: f64, b: f64) -> f64 {
    step_down(a - b)
}

#[inline]
pub fn sub_up(a: f64, b: f64) -> f64 {
    step_up(a - b)
}

/// Lower bound of `a·b`. A product with a zero factor is exactly zero (this
/// also defines `0·∞ = 0`, the interval-arithmetic convention).
#[inline]
pub fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        step_down(a * b)
    }
}

/// Upper bound of `a·b`; `0·∞ = 0` as in [`mul_down`].
#[inline]
pub fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        step_up(a * b)
    }
}

#[inline]
pub fn div_down(a: f64, b: f64) -> f64 {
    if a == 0.0 {
        0.0
    } else {
        step_down(a / b)
    }
}

#[inline]
pub fn div_up(a: f64, b: f64) -> f64 {
    if a == 0.0 {
        0.0
    } else {
        step_up(a / b)
    }
}

/// Lower bound of `√a` for `a ≥ 0`; never below zero.
#[inline]
pub fn sqrt_down(a: f64) -> f64 {
    if a <= 0.0 {
        0.0
    } else {
        step_down(a.sqrt()).max(0.0)
    }
}

#[inline]
pub fn sqrt_up(a: f64) -> f64 {
    if a <= 0.0 {
        0.0
    } else {
        step_up(a.sqrt())
    }
}

/// Upper bound of a sum of non-negative terms, each addition rounded up.
#[inline]
pub fn sum_up(terms: impl IntoIterator<Item = f64>) -> f64 {
    terms.into_iter().fold(0.0, add_up)
}

/// Upper bound of the exact sum of `terms` non-negative floats from
/// `nearest_sum`, their sum in round-to-nearest in any order: one directed
/// operation per sum instead of one per term. Each term goes through at most
/// `m = terms − 1` additions, and an addition's error is at most `u` of its
/// result even in the subnormal range, so `fl(Σ) ≥ (1 − γ_m) Σ`, and
/// `Σ ≤ fl(Σ)/(1 − γ_m) = fl(Σ)(1 + mu/(1 − 2mu)) ≤ fl(Σ)(1 + 3mu)` for
/// `mu ≤ 1/3` (`3m·u` is exact: an integer below 2^53 times a power of two).
/// A non-finite sum stays as it is (`+∞` bounds anything; NaN is kept).
/// Proof: `proofs/pz_rounding.md`, "Sums of magnitudes".
#[inline]
pub fn nonneg_sum_up(nearest_sum: f64, terms: usize) -> f64 {
    debug_assert!(!(nearest_sum < 0.0), "nonneg_sum_up({nearest_sum}, {terms})");
    if terms <= 1 {
        return nearest_sum;
    }
    let m = terms - 1;
    if m > 1 << 50 {
        return f64::INFINITY;
    }
    mul_up_nonneg(nearest_sum, add_up(1.0, (3 * m) as f64 * UNIT_ROUNDOFF))
}

/// Upper bound of `γ_n = n·u / (1 − n·u)`, the relative error bound of a
/// floating-point sum or product chain of depth `n` (Higham, Lemma 3.1).
/// Infinite when `n·u ≥ 1`, which keeps every bound that uses it sound.
#[inline]
pub fn gamma_up(n: usize) -> f64 {
    let nu = mul_up(n as f64, UNIT_ROUNDOFF);
    if nu >= 1.0 {
        return f64::INFINITY;
    }
    div_up(nu, sub_down(1.0, nu))
}

/// Upper bound of the error that `count` floating-point multiplications can
/// pick up from underflow (absolute, independent of the operands).
#[inline]
pub fn underflow_up(count: usize) -> f64 {
    mul_up(count as f64, UNDERFLOW_UNIT)
}

/// Upper bound on `|fl(Σ_k a_k b_k) − Σ_k a_k b_k|` for any evaluation order
/// of a sum of `products` products, given an upper bound `abs_sum ≥ Σ|a_k b_k|`
/// of the magnitudes and `depth` the largest number of operations any single
/// term goes through. Proof: `proofs/pz_rounding.md`.
#[inline]
pub fn dot_error_up(abs_sum: f64, depth: usize, products: usize) -> f64 {
    DotError::new(depth, products).of(abs_sum)
}

/// [`dot_error_up`] for many magnitude bounds with the same depth and
/// product count (the components of one PZ operation): its factor `γ_depth`
/// and underflow term formed once, the same floats as each call.
#[derive(Clone, Copy, Debug)]
pub struct DotError {
    gamma: f64,
    underflow: f64,
}

impl DotError {
    #[inline]
    pub fn new(depth: usize, products: usize) -> Self {
        DotError { gamma: gamma_up(depth), underflow: mul_up(2.0, underflow_up(products)) }
    }

    /// The bound for the magnitude bound `abs_sum`.
    #[inline]
    pub fn of(self, abs_sum: f64) -> f64 {
        add_up(mul_up(self.gamma, abs_sum), self.underflow)
    }
}

#[cfg(test)]
mod tests {
    use super::{add_up, add_up_nonneg, mul_up, mul_up_nonneg, step_down, step_up};

    /// The branch-free steps agree bit for bit with the standard library's
    /// `next_up`/`next_down` (NaN stays NaN).
    #[test]
    fn steps_equal_the_standard_next_up_and_next_down() {
        let special = [0.0, -0.0, f64::MIN_POSITIVE, -f64::MIN_POSITIVE, f64::from_bits(1), -f64::from_bits(1), f64::MAX, f64::MIN, f64::INFINITY, f64::NEG_INFINITY, 1.0, -1.0, f64::EPSILON];
        let mut checked = 0;
        let mut next = crate::test_rng::xorshift64(0x9E37_79B9_7F4A_7C15);
        let random = std::iter::repeat_with(|| f64::from_bits(next()));
        for x in special.into_iter().chain(random.take(1_000_000)) {
            if x.is_nan() {
                assert!(step_up(x).is_nan() && step_down(x).is_nan());
            } else {
                assert_eq!(step_up(x).to_bits(), x.next_up().to_bits(), "up {x:e}");
                assert_eq!(step_down(x).to_bits(), x.next_down().to_bits(), "down {x:e}");
            }
            checked += 1;
        }
        assert!(checked > 1_000_000);
    }

    /// The bound of a nearest sum of magnitudes is at least the exact sum,
    /// checked in exact fixed point (`i128` counts of `2^-shift`, a unit that
    /// divides every term): random sums over a wide range of exponents,
    /// subnormals, and the worst case of recursive summation, a 1 followed by
    /// terms just under half its ulp, each lost entirely (relative error
    /// `(n − 1)·u`).
    #[test]
    fn nonneg_sum_up_bounds_the_exact_sum_of_a_nearest_sum() {
        use super::nonneg_sum_up;
        // `x` in units of 2^-shift, exactly (two power-of-two scalings, so
        // subnormals scale without rounding).
        fn units(x: f64, shift: i32) -> i128 {
            let scaled = x * 2f64.powi(shift / 2) * 2f64.powi(shift - shift / 2);
            assert_eq!(scaled.fract(), 0.0, "{x:e} not a multiple of 2^-{shift}");
            assert!(scaled < 2f64.powi(120));
            scaled as i128
        }
        let mut next = crate::test_rng::xorshift64(0x1234_5678_9ABC_DEF1);
        let lost = 2f64.powi(-53) - 2f64.powi(-105);
        let (mut checked, mut rounded_below, mut tight) = (0, 0, 0.0f64);
        for trial in 0..3_000 {
            let n = 2 + (next() % 2_000) as usize;
            let (kind, shift) = [(0, 92), (1, 1074), (2, 105)][trial % 3];
            let terms: Vec<f64> = (0..n)
                .map(|i| match kind {
                    // Full mantissas in [2^-40, 2^15): multiples of 2^-92.
                    0 => (1.0 + (next() >> 12) as f64 / 2f64.powi(52)) * 2f64.powi((next() % 55) as i32 - 40),
                    1 => f64::from_bits(next() % (1 << 40)),
                    _ if i == 0 => 1.0,
                    _ => lost,
                })
                .collect();
            let exact: i128 = terms.iter().map(|&x| units(x, shift)).sum();
            let nearest: f64 = terms.iter().sum();
            let bound = units(nonneg_sum_up(nearest, n), shift);
            assert!(bound >= exact, "trial {trial}: {n} terms of kind {kind}, bound below the exact sum");
            rounded_below += usize::from(units(nearest, shift) < exact);
            tight = tight.max(exact as f64 / bound as f64);
            checked += 1;
        }
        assert_eq!(checked, 3_000);
        assert!(rounded_below >= 1_000, "the nearest sums must fall below the exact ones ({rounded_below})");
        // Not vacuous: some bound is within a relative 10⁻¹³ of its sum.
        assert!(tight > 1.0 - 1e-13, "bound looser than expected: {tight}");
        assert_eq!(nonneg_sum_up(f64::INFINITY, 5), f64::INFINITY);
        assert!(nonneg_sum_up(f64::NAN, 5).is_nan());
        assert_eq!(nonneg_sum_up(0.0, 1_000), 0.0);
    }

    /// On magnitudes (`≥ 0`, including `−0`, subnormals, `MAX` and `+∞`) the
    /// cheaper sum and product round exactly as `add_up` and `mul_up`.
    #[test]
    fn nonneg_sum_and_product_equal_the_general_ones_on_magnitudes() {
        let special = [0.0, -0.0, f64::from_bits(1), f64::MIN_POSITIVE, 0.5, 1.0, f64::EPSILON, 1e300, f64::MAX, f64::INFINITY];
        let mut next = crate::test_rng::xorshift64(0x2545_F491_4F6C_DD1D);
        let mut checked = 0;
        for _ in 0..400_000 {
            let pick = |r: u64| if r % 8 == 0 { special[(r / 8) as usize % special.len()] } else { f64::from_bits(r >> 1) };
            let (a, b) = (pick(next()), pick(next()));
            if a.is_nan() || b.is_nan() {
                continue;
            }
            assert_eq!(add_up_nonneg(a, b).to_bits(), add_up(a, b).to_bits(), "add {a:e} {b:e}");
            assert_eq!(mul_up_nonneg(a, b).to_bits(), mul_up(a, b).to_bits(), "mul {a:e} {b:e}");
            checked += 1;
        }
        assert!(checked > 300_000, "only {checked} pairs checked");
    }

    /// The magnitude step is the next bit pattern of `|x|` for every finite
    /// `x` and keeps `±∞` and NaN: on every sign, subnormals and random bits.
    #[test]
    fn step_up_nonneg_is_the_next_pattern_of_the_magnitude() {
        use super::step_up_nonneg;
        let special = [0.0, -0.0, f64::from_bits(1), -f64::from_bits(1), f64::MIN_POSITIVE, f64::MAX, -f64::MAX, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN, 1.0, -1.0];
        let mut next = crate::test_rng::xorshift64(0x9E37_79B9_7F4A_7C15);
        let mut checked = 0;
        for x in special.into_iter().chain(std::iter::repeat_with(|| f64::from_bits(next())).take(1_000_000)) {
            let want = if x.is_finite() { f64::from_bits(x.abs().to_bits() + 1) } else { x };
            assert_eq!(step_up_nonneg(x).to_bits(), want.to_bits(), "{x:e}");
            if x >= 0.0 {
                assert_eq!(step_up_nonneg(x).to_bits(), x.next_up().to_bits(), "{x:e}");
            }
            checked += 1;
        }
        assert_eq!(checked, 1_000_000 + special.len());
    }
}
