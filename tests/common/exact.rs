//! Error-free arithmetic for the soundness tests: every binary64 value is a
//! dyadic rational `m · 2^e`, and sums and products of dyadics are dyadics, so
//! polynomials in float data evaluate exactly. `sin`/`cos` of a dyadic are
//! enclosed in a fixed-point interval with 2^-320 resolution and directed
//! (floor/ceil) rounding, far below any float-level width under test.

#![allow(dead_code)]

use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};
use std::cmp::Ordering;

#[derive(Clone, Debug)]
pub struct Dy {
    m: BigInt,
    e: i64,
}

impl Dy {
    pub fn zero() -> Dy {
        Dy { m: BigInt::zero(), e: 0 }
    }

    pub fn from_big(m: BigInt) -> Dy {
        Dy { m, e: 0 }
    }

    pub fn from_int(i: i64) -> Dy {
        Dy { m: BigInt::from(i), e: 0 }
    }

    /// Exact value of a finite float.
    pub fn from_f64(x: f64) -> Dy {
        assert!(x.is_finite(), "Dy::from_f64({x})");
        if x == 0.0 {
            return Dy::zero();
        }
        let bits = x.to_bits();
        let sign = if bits >> 63 == 1 { -1 } else { 1 };
        let exp = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        let (mant, e) = if exp == 0 { (frac, -1074) } else { (frac | (1u64 << 52), exp - 1075) };
        Dy { m: BigInt::from(mant) * sign, e }
    }

    pub fn add(&self, o: &Dy) -> Dy {
        if self.m.is_zero() {
            return o.clone();
        }
        if o.m.is_zero() {
            return self.clone();
        }
        let e = self.e.min(o.e);
        let a = &self.m << ((self.e - e) as usize);
        let b = &o.m << ((o.e - e) as usize);
        Dy { m: a + b, e }
    }

    pub fn neg(&self) -> Dy {
        Dy { m: -&self.m, e: self.e }
    }

    pub fn sub(&self, o: &Dy) -> Dy {
        self.add(&o.neg())
    }

    pub fn mul(&self, o: &Dy) -> Dy {
        Dy { m: &self.m * &o.m, e: self.e + o.e }
    }

    pub fn powi(&self, n: u32) -> Dy {
        (0..n).fold(Dy::from_int(1), |acc, _| acc.mul(self))
    }

    pub fn abs(&self) -> Dy {
        Dy { m: self.m.abs(), e: self.e }
    }

    pub fn signum(&self) -> i32 {
        if self.m.is_zero() {
            0
        } else if self.m.is_positive() {
            1
        } else {
            -1
        }
    }

    pub fn cmp(&self, o: &Dy) -> Ordering {
        self.sub(o).signum().cmp(&0)
    }

    pub fn le(&self, o: &Dy) -> bool {
        self.cmp(o) != Ordering::Greater
    }

    /// Nearest float (for messages only).
    pub fn approx(&self) -> f64 {
        let bits = self.m.bits() as i64;
        let shift = (bits - 60).max(0);
        let m: BigInt = &self.m >> (shift as usize);
        let mf: f64 = m.to_string().parse().unwrap();
        mf * 2f64.powi((self.e + shift) as i32)
    }

    /// `floor(self · 2^f)` and `ceil(self · 2^f)`.
    fn scaled_floor_ceil(&self, f: i64) -> (BigInt, BigInt) {
        let s = self.e + f;
        if s >= 0 {
            let v = &self.m << (s as usize);
            (v.clone(), v)
        } else {
            let d = BigInt::one() << ((-s) as usize);
            let fl = floor_div(&self.m, &d);
            let exact = &fl * &d == self.m;
            let ce = if exact { fl.clone() } else { &fl + 1 };
            (fl, ce)
        }
    }
}

/// `true` when `|value| ≤ bound` (bound may be `+∞`).
pub fn within(value: &Dy, bound: f64) -> bool {
    bound == f64::INFINITY || value.abs().le(&Dy::from_f64(bound))
}

fn floor_div(a: &BigInt, d: &BigInt) -> BigInt {
    let q = a / d;
    if (a % d).is_negative() {
        q - 1
    } else {
        q
    }
}

const F: i64 = 320;

/// A real interval `[lo · 2^-F, hi · 2^-F]` with directed rounding.
#[derive(Clone, Debug)]
pub struct Fix {
    pub lo: BigInt,
    pub hi: BigInt,
}

impl Fix {
    pub fn from_dy(x: &Dy) -> Fix {
        let (lo, hi) = x.scaled_floor_ceil(F);
        Fix { lo, hi }
    }

    fn int(i: i64) -> Fix {
        let v = BigInt::from(i) << (F as usize);
        Fix { lo: v.clone(), hi: v }
    }

    fn add(&self, o: &Fix) -> Fix {
        Fix { lo: &self.lo + &o.lo, hi: &self.hi + &o.hi }
    }

    fn neg(&self) -> Fix {
        Fix { lo: -&self.hi, hi: -&self.lo }
    }

    fn mul(&self, o: &Fix) -> Fix {
        let p = [&self.lo * &o.lo, &self.lo * &o.hi, &self.hi * &o.lo, &self.hi * &o.hi];
        let d = BigInt::one() << (F as usize);
        let lo = p.iter().min().unwrap();
        let hi = p.iter().max().unwrap();
        let flo = floor_div(lo, &d);
        let fhi = -floor_div(&-hi, &d);
        Fix { lo: flo, hi: fhi }
    }

    fn div_int(&self, k: i64) -> Fix {
        let d = BigInt::from(k);
        Fix { lo: floor_div(&self.lo, &d), hi: -floor_div(&-&self.hi, &d) }
    }

    fn widen(&self, r: &BigInt) -> Fix {
        Fix { lo: &self.lo - r, hi: &self.hi + r }
    }

    pub fn lo_dy(&self) -> Dy {
        Dy { m: self.lo.clone(), e: -F }
    }

    pub fn hi_dy(&self) -> Dy {
        Dy { m: self.hi.clone(), e: -F }
    }

    fn mag_hi(&self) -> BigInt {
        self.lo.abs().max(self.hi.abs())
    }
}

/// Enclosures of `sin x` and `cos x` for a dyadic `|x| ≤ 64`, by Taylor series
/// with a Lagrange remainder, evaluated in directed fixed point.
pub fn sin_cos(x: &Dy) -> (Fix, Fix) {
    assert!(x.abs().le(&Dy::from_int(64)), "sin_cos only for |x| ≤ 64");
    if x.signum() == 0 {
        return (Fix::int(0), Fix::int(1));
    }
    let xf = Fix::from_dy(x);
    let mut sin = Fix::int(0);
    let mut cos = Fix::int(0);
    let mut term = Fix::int(1); // x^n / n!
    let mut n: i64 = 0;
    loop {
        match n % 4 {
            0 => cos = cos.add(&term),
            1 => sin = sin.add(&term),
            2 => cos = cos.add(&term.neg()),
            _ => sin = sin.add(&term.neg()),
        }
        n += 1;
        term = term.mul(&xf).div_int(n);
        // Stop when the next term is below 2^-330 relative to the scale and
        // past the point where terms decrease (n > |x|).
        if n > 70 && term.mag_hi() <= BigInt::from(1) {
            break;
        }
        assert!(n < 2000);
    }
    // Lagrange remainder of both series: |x|^n / n! ≤ |term| (directed) + 1 ulp.
    let r = term.mag_hi() + 1;
    (sin.widen(&r), cos.widen(&r))
}

/// Is the real interval `fix` inside `[center − rem, center + rem]`?
pub fn fix_within(fix: &Fix, center: &Dy, rem: f64) -> bool {
    if rem == f64::INFINITY {
        return true;
    }
    let r = Dy::from_f64(rem);
    center.sub(&r).le(&fix.lo_dy()) && fix.hi_dy().le(&center.add(&r))
}
