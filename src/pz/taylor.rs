//! Taylor enclosures of `sin` and `cos` of a scalar PZ (MATH A23–A25):
//!
//! `f(P) ⊆ Σ_{m ≤ d} f^(m)(c)/m! · (P − c)^m  ⊕  f^(d+1)([P]) · [(P − c)^(d+1)] / (d+1)!`
//!
//! Derivatives at the centre are rigorous interval enclosures; `[P]` is the
//! interval hull of `P` (it contains `c`, hence every intermediate point of
//! Lagrange's form). The remainder interval is an ordinary interval product,
//! so its sign and magnitude are never lost. Proof: `proofs/pz_taylor.md`.

use super::{IndetId, Pz};
use crate::interval::{sin_cos_point, Interval};

/// Where the Lagrange remainder of a Taylor enclosure goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RemainderAs {
    /// Into the independent remainder.
    Independent,
    /// As the coefficient of this (fresh) indeterminate, so that later uses of
    /// the same enclosure stay correlated.
    Indeterminate(IndetId),
}

/// Parameters of [`Pz::sin`] and [`Pz::cos`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaylorOptions {
    /// Degree `d` of the Taylor polynomial (0 = mean-value form).
    pub degree: u32,
    pub remainder: RemainderAs,
}

impl Default for TaylorOptions {
    fn default() -> Self {
        TaylorOptions { degree: 2, remainder: RemainderAs::Independent }
    }
}

#[derive(Clone, Copy)]
enum Fun {
    Sin,
    Cos,
}

/// `m`-th derivative of sin or cos over an interval: sin, cos, −sin, −cos, …
fn derivative(f: Fun, m: u32, s: Interval, c: Interval) -> Interval {
    let phase = m + if matches!(f, Fun::Cos) { 1 } else { 0 };
    match phase % 4 {
        0 => s,
        1 => c,
        2 => -s,
        _ => -c,
    }
}

impl Pz<1> {
    /// Enclosure of `{sin p : p ∈ self}` correlated with `self`.
    pub fn sin(&self, opts: &TaylorOptions) -> Pz<1> {
        taylor(self, Fun::Sin, opts)
    }

    /// Enclosure of `{cos p : p ∈ self}` correlated with `self`.
    pub fn cos(&self, opts: &TaylorOptions) -> Pz<1> {
        taylor(self, Fun::Cos, opts)
    }
}

fn taylor(p: &Pz<1>, f: Fun, opts: &TaylorOptions) -> Pz<1> {
    let c = p.center[0];
    let whole = p.to_interval();
    if !whole.is_bounded() {
        return Pz { rem: [1.0], ..Pz::scalar(0.0) };
    }
    let (sc, cc) = sin_cos_point(c);
    let (sw, cw) = whole.sin_cos();
    // δ = P − c: same monomials and remainder, zero centre (exact).
    let delta = Pz { center: [0.0], ..p.clone() };

    let mut out = Pz::scalar(0.0);
    let mut power = Pz::scalar(1.0);
    let mut inv_fact = Interval::ONE;
    for m in 0..=opts.degree {
        if m > 0 {
            power = power.mul(&delta);
            inv_fact = inv_fact / Interval::point(m as f64);
        }
        let a = derivative(f, m, sc, cc) * inv_fact;
        out = out.add(&power.scale_interval(a));
    }
    let d1 = opts.degree + 1;
    let power = power.mul(&delta);
    let inv_fact = inv_fact / Interval::point(d1 as f64);
    let r = derivative(f, d1, sw, cw) * power.to_interval() * inv_fact;
    if !r.is_bounded() {
        // The power of P − c overflowed: only the trivial enclosure is left.
        return Pz { rem: [1.0], ..Pz::scalar(0.0) };
    }
    let tail = match opts.remainder {
        RemainderAs::Independent => Pz::from_interval(r, super::IntervalAs::Remainder).expect("bounded remainder"),
        RemainderAs::Indeterminate(id) => Pz::scalar(r.mid()).add(&Pz::scalar_linear(0.0, r.rad(), id)),
    };
    let out = out.add(&tail);
    // sin and cos never leave [-1, 1]: an enclosure that covers all of it is
    // replaced by the constant [-1, 1], which is sound and no wider.
    let hull = out.to_interval();
    if hull.lo() <= -1.0 && hull.hi() >= 1.0 {
        return Pz { rem: [1.0], ..Pz::scalar(0.0) };
    }
    out
}
