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
/// (`+∞` and NaN are kept). Bit for bit `f64::next_up` on `x ≥ −0`; on a
/// negative `x` it gives `next_up(|x|) > x`, still an upper bound, only loose.
#[inline(always)]
fn step_up_nonneg(x: f64) -> f64 {
    const INF_BITS: u64 = 0x7ff0_0000_0000_0000;
    let b = x.to_bits() & !(1u64 << 63);
    if b >= INF_BITS {
        x
    } else {
        f64::from_bits(b + 1)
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
    add_up(mul_up(gamma_up(depth), abs_sum), mul_up(2.0, underflow_up(products)))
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
}
