//! The closed interval type and its arithmetic (`+ − × ÷`, square, integer
//! power, hull, intersection). Elementary functions are in `elementary.rs`.

use super::round::*;
use crate::error::{Error, Result};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A closed, non-empty interval `[lo, hi]` of real numbers.
///
/// Invariants: neither end is NaN and `lo ≤ hi`. Ends may be infinite: an
/// operation whose result overflows returns an unbounded interval, which is
/// still a sound enclosure. There is no empty interval; operations that would
/// produce one return an error (or `None`, for [`Interval::intersection`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    lo: f64,
    hi: f64,
}

impl Default for Interval {
    fn default() -> Self {
        Interval::ZERO
    }
}

impl Interval {
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };
    /// `[-1, 1]`, the range of one indeterminate.
    pub const UNIT: Interval = Interval { lo: -1.0, hi: 1.0 };
    pub const ENTIRE: Interval = Interval { lo: f64::NEG_INFINITY, hi: f64::INFINITY };

    /// # Errors
    /// `Domain` if an end is NaN, if `lo > hi` (empty), or if the interval
    /// contains no real number (`[+∞, +∞]`, `[−∞, −∞]`).
    pub fn new(lo: f64, hi: f64) -> Result<Self> {
        if lo.is_nan() || hi.is_nan() {
            return Err(Error::domain(format!("interval end is NaN: [{lo}, {hi}]")));
        }
        if lo > hi {
            return Err(Error::domain(format!("empty interval: [{lo}, {hi}] has lo > hi")));
        }
        if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(Error::domain(format!("interval [{lo}, {hi}] contains no real number")));
        }
        Ok(Interval { lo, hi })
    }

    /// Internal constructor for results whose ends were computed by outward
    /// rounding from valid intervals. Ends that came out NaN (only possible
    /// from `∞ − ∞`) are widened to the whole line, which is sound.
    #[inline]
    pub(crate) fn from_rounded(lo: f64, hi: f64) -> Self {
        let lo = if lo.is_nan() { f64::NEG_INFINITY } else { lo };
        let hi = if hi.is_nan() { f64::INFINITY } else { hi };
        debug_assert!(lo <= hi, "outward rounding produced [{lo}, {hi}]");
        Interval { lo, hi }
    }

    /// Constructor for the ends of a sum, difference or product of valid
    /// intervals, which are never NaN: a lower end is never `+∞` and an
    /// upper end never `−∞` (`step_down` never returns `+∞`, `step_up` never
    /// `−∞`), so `∞ − ∞` cannot arise, and `0·∞` is excluded by `mul_down`
    /// and `mul_up`. [`Interval::from_rounded`]'s NaN test would never fire.
    #[inline(always)]
    fn from_ends_of_arithmetic(lo: f64, hi: f64) -> Self {
        debug_assert!(!lo.is_nan() && !hi.is_nan() && lo <= hi, "interval arithmetic produced [{lo}, {hi}]");
        Interval { lo, hi }
    }

    /// The degenerate interval `[x, x]`.
    ///
    /// # Panics
    /// If `x` is NaN or infinite (use [`Interval::new`] for checked input).
    #[inline]
    #[track_caller]
    pub fn point(x: f64) -> Self {
        assert!(x.is_finite(), "Interval::point of a non-finite value {x}");
        Interval { lo: x, hi: x }
    }

    /// `[c − r, c + r]` rounded outward (`r ≥ 0`).
    ///
    /// # Panics
    /// If `c` is not finite or `r` is negative or NaN.
    #[track_caller]
    pub fn centered(c: f64, r: f64) -> Self {
        assert!(c.is_finite() && r >= 0.0, "Interval::centered({c}, {r})");
        Interval { lo: sub_down(c, r), hi: add_up(c, r) }
    }

    #[inline]
    pub fn lo(self) -> f64 {
        self.lo
    }
    #[inline]
    pub fn hi(self) -> f64 {
        self.hi
    }

    /// A float inside the interval near its centre (not a bound).
    pub fn mid(self) -> f64 {
        if self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY {
            return 0.0;
        }
        if self.lo == f64::NEG_INFINITY {
            return f64::MIN;
        }
        if self.hi == f64::INFINITY {
            return f64::MAX;
        }
        let m = 0.5 * self.lo + 0.5 * self.hi;
        m.clamp(self.lo, self.hi)
    }

    /// Upper bound of the radius about [`Interval::mid`]: `[lo, hi] ⊆ mid ± rad`.
    pub fn rad(self) -> f64 {
        let m = self.mid();
        sub_up(m, self.lo).max(sub_up(self.hi, m))
    }

    /// Upper bound of the width `hi − lo`.
    pub fn width(self) -> f64 {
        sub_up(self.hi, self.lo)
    }

    /// Magnitude: `max |x|` over the interval (exact).
    pub fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// Mignitude: `min |x|` over the interval (exact).
    pub fn mig(self) -> f64 {
        if self.contains(0.0) {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }

    #[inline]
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    pub fn contains_interval(self, other: Interval) -> bool {
        self.lo <= other.lo && other.hi <= self.hi
    }

    pub fn is_point(self) -> bool {
        self.lo == self.hi
    }

    pub fn is_bounded(self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    /// Smallest interval containing both.
    pub fn hull(self, other: Interval) -> Self {
        Interval { lo: self.lo.min(other.lo), hi: self.hi.max(other.hi) }
    }

    /// The common part, `None` when the two do not meet.
    pub fn intersection(self, other: Interval) -> Option<Self> {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        (lo <= hi).then_some(Interval { lo, hi })
    }

    pub fn abs(self) -> Self {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            -self
        } else {
            Interval { lo: 0.0, hi: self.mag() }
        }
    }

    /// `{x² : x ∈ self}` (tighter than `self * self`).
    pub fn sqr(self) -> Self {
        let m = self.mig();
        let big = self.mag();
        // A square is never negative, even when rounding down underflows.
        Interval { lo: mul_down(m, m).max(0.0), hi: mul_up(big, big) }
    }

    /// `{xⁿ : x ∈ self}` by binary powering of the endpoint magnitudes; the
    /// rounding of each of the `O(log n)` products is outward.
    pub fn powi(self, n: u32) -> Self {
        match n {
            0 => Interval::ONE,
            1 => self,
            _ if n % 2 == 0 => {
                let (m, big) = (self.mig(), self.mag());
                Interval { lo: pow_down(m, n), hi: pow_up(big, n) }
            }
            _ => {
                // Odd powers are monotone.
                let lo = if self.lo >= 0.0 { pow_down(self.lo, n) } else { -pow_up(-self.lo, n) };
                let hi = if self.hi >= 0.0 { pow_up(self.hi, n) } else { -pow_down(-self.hi, n) };
                Interval { lo, hi }
            }
        }
    }

    /// Division that reports a divisor containing zero instead of widening.
    ///
    /// # Errors
    /// `Domain` if `0 ∈ rhs`.
    pub fn checked_div(self, rhs: Interval) -> Result<Self> {
        if rhs.contains(0.0) {
            return Err(Error::domain(format!("division by an interval containing zero: {rhs:?}")));
        }
        Ok(div_nonzero(self, rhs))
    }

    /// `[a, a] · [b, b]` without the sign case analysis: for two points
    /// every case of `×` rounds the one product `a b` down and up, in this
    /// operand order, so these are its ends bit for bit (proof:
    /// interval_arithmetic.md, I2; test
    /// `constant_operations_equal_the_products_with_point_intervals`).
    ///
    /// # Panics
    /// If `a` or `b` is not finite, as [`Interval::point`].
    #[inline]
    #[track_caller]
    pub fn product_of_points(a: f64, b: f64) -> Self {
        assert!(a.is_finite() && b.is_finite(), "Interval::product_of_points of a non-finite value {a} or {b}");
        Interval::from_ends_of_arithmetic(mul_down(a, b), mul_up(a, b))
    }

    /// `self · s` for a float `s` (rounded outward).
    #[inline]
    pub fn scale(self, s: f64) -> Self {
        // `self · [s, s]` by the sign case analysis, whose cases collapse for
        // a point factor: the same ends in the same roundings, either operand
        // order (proof: interval_arithmetic.md, I2).
        assert!(s.is_finite(), "Interval::scale by a non-finite {s}");
        if s >= 0.0 {
            Interval::from_ends_of_arithmetic(mul_down(self.lo, s), mul_up(self.hi, s))
        } else {
            Interval::from_ends_of_arithmetic(mul_down(self.hi, s), mul_up(self.lo, s))
        }
    }
}

/// `xⁿ` for `x ≥ 0`, rounded down.
fn pow_down(x: f64, n: u32) -> f64 {
    let (mut base, mut e, mut acc) = (x, n, 1.0);
    while e > 0 {
        if e & 1 == 1 {
            acc = mul_down(acc, base);
        }
        e >>= 1;
        if e > 0 {
            base = mul_down(base, base);
        }
    }
    acc.max(0.0)
}

/// `xⁿ` for `x ≥ 0`, rounded up.
fn pow_up(x: f64, n: u32) -> f64 {
    let (mut base, mut e, mut acc) = (x, n, 1.0);
    while e > 0 {
        if e & 1 == 1 {
            acc = mul_up(acc, base);
        }
        e >>= 1;
        if e > 0 {
            base = mul_up(base, base);
        }
    }
    acc
}

fn div_nonzero(a: Interval, b: Interval) -> Interval {
    let c = [
        (a.lo, b.lo),
        (a.lo, b.hi),
        (a.hi, b.lo),
        (a.hi, b.hi),
    ];
    let lo = c.iter().map(|&(x, y)| div_down(x, y)).fold(f64::INFINITY, f64::min);
    let hi = c.iter().map(|&(x, y)| div_up(x, y)).fold(f64::NEG_INFINITY, f64::max);
    Interval::from_rounded(lo, hi)
}

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval { lo: -self.hi, hi: -self.lo }
    }
}

impl Add for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, rhs: Interval) -> Interval {
        Interval::from_ends_of_arithmetic(add_down(self.lo, rhs.lo), add_up(self.hi, rhs.hi))
    }
}

impl Sub for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, rhs: Interval) -> Interval {
        Interval::from_ends_of_arithmetic(sub_down(self.lo, rhs.hi), sub_up(self.hi, rhs.lo))
    }
}

impl Mul for Interval {
    type Output = Interval;
    /// Case analysis on the signs (two products in all but the mixed case).
    /// Inlined at every call site, so that each site's branches are
    /// predicted on their own (a shared copy mispredicts on thin intervals
    /// of mixed signs).
    #[inline(always)]
    fn mul(self, rhs: Interval) -> Interval {
        let (a, b, c, d) = (self.lo, self.hi, rhs.lo, rhs.hi);
        let (lo, hi) = if a >= 0.0 {
            if c >= 0.0 {
                (mul_down(a, c), mul_up(b, d))
            } else if d <= 0.0 {
                (mul_down(b, c), mul_up(a, d))
            } else {
                (mul_down(b, c), mul_up(b, d))
            }
        } else if b <= 0.0 {
            if c >= 0.0 {
                (mul_down(a, d), mul_up(b, c))
            } else if d <= 0.0 {
                (mul_down(b, d), mul_up(a, c))
            } else {
                (mul_down(a, d), mul_up(a, c))
            }
        } else if c >= 0.0 {
            (mul_down(a, d), mul_up(b, d))
        } else if d <= 0.0 {
            (mul_down(b, c), mul_up(a, c))
        } else {
            (mul_down(a, d).min(mul_down(b, c)), mul_up(a, c).max(mul_up(b, d)))
        };
        Interval::from_ends_of_arithmetic(lo, hi)
    }
}

/// Division; a divisor that contains zero gives [`Interval::ENTIRE`]
/// (a sound, documented result; use [`Interval::checked_div`] to get an error).
impl Div for Interval {
    type Output = Interval;
    fn div(self, rhs: Interval) -> Interval {
        if rhs.contains(0.0) {
            Interval::ENTIRE
        } else {
            div_nonzero(self, rhs)
        }
    }
}

macro_rules! scalar_ops {
    ($($tr:ident $f:ident),*) => {$(
        impl $tr<f64> for Interval {
            type Output = Interval;
            #[inline]
            #[track_caller]
            fn $f(self, rhs: f64) -> Interval { self.$f(Interval::point(rhs)) }
        }
        impl $tr<Interval> for f64 {
            type Output = Interval;
            #[inline]
            #[track_caller]
            fn $f(self, rhs: Interval) -> Interval { Interval::point(self).$f(rhs) }
        }
    )*};
}
scalar_ops!(Add add, Sub sub, Mul mul, Div div);

impl std::fmt::Display for Interval {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[{:e}, {:e}]", self.lo, self.hi)
    }
}
