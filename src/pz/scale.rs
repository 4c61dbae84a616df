//! Multiplication by constants: a float, an interval, or (for a scalar PZ) a
//! constant interval vector or matrix. Proof: `proofs/pz_scale.md`.

use super::Pz;
use crate::interval::round::{add_up, dot_error_up, mul_up};
use crate::interval::Interval;

/// Remainder of `m·P ⊕ ρ·[P]` for one component: `|m| r + ρ (A + r)` plus
/// the rounding of the `n` products `m · g` (each `≤ u|m||g| + underflow`).
fn scaled_rem(m: f64, rho: f64, a: f64, r: f64, n: usize) -> f64 {
    let spread = mul_up(rho, add_up(a, r));
    let own = mul_up(m.abs(), r);
    let rounding = dot_error_up(mul_up(m.abs(), a), 1, n);
    add_up(add_up(spread, own), rounding)
}

impl<const N: usize> Pz<N> {
    /// `s · self` for a float `s`.
    ///
    /// # Panics
    /// If `s` is not finite.
    #[track_caller]
    pub fn scale(&self, s: f64) -> Pz<N> {
        self.scale_interval(Interval::point(s))
    }

    /// `{a · p : a ∈ iv, p ∈ self}` ⊆ `mid(iv)·self ⊕ rad(iv)·(|c| + Σ|g| + r)·[-1, 1]`.
    ///
    /// # Panics
    /// If `iv` is unbounded.
    #[track_caller]
    pub fn scale_interval(&self, iv: Interval) -> Pz<N> {
        assert!(iv.is_bounded(), "Pz::scale_interval by unbounded {iv}");
        let (m, rho) = (iv.mid(), if iv.is_point() { 0.0 } else { iv.rad() });
        let a = self.abs_sum_up();
        let n = self.len() + 1;
        let rem = std::array::from_fn(|k| scaled_rem(m, rho, a[k], self.rem[k], n));
        Pz::from_parts(
            self.vars.clone(),
            self.center.map(|c| m * c),
            self.rows.clone(),
            self.coeffs.iter().map(|g| g.map(|x| m * x)).collect(),
            rem,
        )
        .prune()
    }
}

impl Pz<1> {
    /// `{p · a : p ∈ self, a ∈ ivs}` as a PZ in `R^N`: a scalar PZ times a
    /// constant interval 3-vector (`N = 3`) or row-major 3×3 matrix (`N = 9`).
    ///
    /// # Panics
    /// If an interval is unbounded.
    #[track_caller]
    pub fn outer_intervals<const N: usize>(&self, ivs: &[Interval; N]) -> Pz<N> {
        assert!(ivs.iter().all(|iv| iv.is_bounded()), "Pz::outer_intervals of an unbounded interval");
        let mid = ivs.map(|iv| iv.mid());
        let rad = ivs.map(|iv| if iv.is_point() { 0.0 } else { iv.rad() });
        let (a, r, n) = (self.abs_sum_up()[0], self.rem[0], self.len() + 1);
        let rem = std::array::from_fn(|k| scaled_rem(mid[k], rad[k], a, r, n));
        Pz::from_parts(
            self.vars.clone(),
            mid.map(|m| m * self.center[0]),
            self.rows.clone(),
            self.coeffs.iter().map(|g| mid.map(|m| m * g[0])).collect(),
            rem,
        )
        .prune()
    }
}
