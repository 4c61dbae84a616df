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
    /// As the coefficient of this indeterminate, so that later uses of the
    /// same enclosure stay correlated. It must be fresh: an indeterminate that
    /// already occurs in the argument, or that another function of the same
    /// call ([`Pz::sin_cos`]) also asks for, would tie the remainder to values
    /// it does not depend on; such a request gets the independent remainder.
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
        let [s] = taylor(self, [(Fun::Sin, opts)]);
        s
    }

    /// Enclosure of `{cos p : p ∈ self}` correlated with `self`.
    pub fn cos(&self, opts: &TaylorOptions) -> Pz<1> {
        let [c] = taylor(self, [(Fun::Cos, opts)]);
        c
    }

    /// `(self.sin(sin_opts), self.cos(cos_opts))`, the same two PZs float
    /// for float, with the powers of `P − c` formed once for both.
    pub fn sin_cos(&self, sin_opts: &TaylorOptions, cos_opts: &TaylorOptions) -> (Pz<1>, Pz<1>) {
        let [s, c] = taylor(self, [(Fun::Sin, sin_opts), (Fun::Cos, cos_opts)]);
        (s, c)
    }
}

fn trivial() -> Pz<1> {
    Pz { rem: [1.0], ..Pz::scalar(0.0) }
}

/// The Taylor enclosures of several functions of one PZ. Every function
/// sees the same sequence of powers `(P − c)^m` and factorials (each formed
/// from the previous one by the same operation), so sharing them changes no
/// float.
fn taylor<const F: usize>(p: &Pz<1>, funs: [(Fun, &TaylorOptions); F]) -> [Pz<1>; F] {
    let c = p.center[0];
    let whole = p.to_interval();
    if !whole.is_bounded() {
        return std::array::from_fn(|_| trivial());
    }
    let (sc, cc) = sin_cos_point(c);
    let (sw, cw) = whole.sin_cos();
    // δ = P − c: same monomials and remainder, zero centre (exact).
    let delta = Pz { center: [0.0], ..p.clone() };
    let top = funs.iter().map(|(_, o)| o.degree).max().unwrap_or(0) + 1;
    // powers[m] = δ^m and inv_facts[m] ⊇ 1/m!, for m = 0..=top.
    let mut powers = vec![Pz::scalar(1.0)];
    let mut inv_facts = vec![Interval::ONE];
    for m in 1..=top {
        let next = powers[m as usize - 1].mul(&delta);
        powers.push(next);
        inv_facts.push(inv_facts[m as usize - 1] / Interval::point(m as f64));
    }
    // A remainder indeterminate must occur nowhere else (`RemainderAs`).
    let fresh = |id: IndetId| !p.vars.contains(&id) && funs.iter().filter(|(_, o)| o.remainder == RemainderAs::Indeterminate(id)).count() == 1;
    funs.map(|(f, opts)| {
        let mut out = Pz::scalar(0.0);
        for m in 0..=opts.degree as usize {
            let a = derivative(f, m as u32, sc, cc) * inv_facts[m];
            out = out.add(&powers[m].scale_interval(a));
        }
        let d1 = opts.degree + 1;
        let r = derivative(f, d1, sw, cw) * powers[d1 as usize].to_interval() * inv_facts[d1 as usize];
        if !r.is_bounded() {
            // The power of P − c overflowed: only the trivial enclosure is left.
            return trivial();
        }
        let tail = match opts.remainder {
            RemainderAs::Indeterminate(id) if fresh(id) => Pz::scalar(r.mid()).add(&Pz::scalar_linear(0.0, r.rad(), id)),
            _ => Pz::from_interval(r, super::IntervalAs::Remainder).expect("bounded remainder"),
        };
        let out = out.add(&tail);
        // sin and cos never leave [-1, 1]: an enclosure that covers all of it is
        // replaced by the constant [-1, 1], which is sound and no wider.
        let hull = out.to_interval();
        if hull.lo() <= -1.0 && hull.hi() >= 1.0 {
            return trivial();
        }
        out
    })
}
