//! Order reduction (MATH A26): fold monomials into the remainder.
//!
//! Which monomials go first matters for planning: those that involve any
//! indeterminate other than the trajectory parameters `k` are folded before
//! any `k`-only monomial, so the polynomials the optimiser slices survive;
//! among the others, monomials linear in a single tracking-error
//! indeterminate are kept longest (norm-aware bounds use them).
//! A folded monomial whose exponents are all even ranges over `[0, g]`, so it
//! moves the centre by `g/2` and adds `|g|/2` to the remainder (once: halving
//! twice is a known bug of other implementations). Proof: `proofs/pz_reduce.md`.

use super::coeff::{abs, norm};
use super::exponent::{all_even, lane};
use super::{IndetKind, Pz};
use crate::interval::round::{add_up, dot_error_up, mul_up};

/// Parameters of [`Pz::reduce`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReduceOptions {
    /// Fold every monomial whose coefficient norm is below this (0 disables).
    pub threshold: f64,
    /// Keep at most this many monomials.
    pub max_monomials: usize,
    /// Fold every monomial in which one indeterminate has a larger exponent.
    pub max_degree: u8,
}

impl Default for ReduceOptions {
    fn default() -> Self {
        ReduceOptions { threshold: 0.0, max_monomials: usize::MAX, max_degree: super::MAX_DEGREE }
    }
}

impl<const N: usize> Pz<N> {
    /// A PZ with fewer monomials that contains `self`.
    pub fn reduce(&self, opts: &ReduceOptions) -> Pz<N> {
        let n = self.len();
        let mut fold = vec![false; n];
        // Tiers: 2 = k-only (what the optimiser slices), 1 = linear in one
        // tracking-error indeterminate (what norm-aware bounds exploit),
        // 0 = everything else; lower tiers are folded first.
        let mut candidates: Vec<(u8, f64, usize)> = Vec::with_capacity(n);
        for i in 0..n {
            let nrm = norm(&self.coeffs[i]);
            let too_high = (0..self.vars.len()).any(|l| lane(self.row(i), l) > opts.max_degree);
            if too_high || nrm < opts.threshold {
                fold[i] = true;
            } else {
                let row = self.row(i);
                let k_only = (0..self.vars.len()).all(|l| lane(row, l) == 0 || self.vars[l].is_k());
                let used: Vec<usize> = (0..self.vars.len()).filter(|&l| lane(row, l) != 0).collect();
                let tracking_linear = used.len() == 1
                    && lane(row, used[0]) == 1
                    && matches!(self.vars[used[0]].kind(), IndetKind::TrackingPos | IndetKind::TrackingVel | IndetKind::TrackingAcc);
                candidates.push((if k_only { 2 } else if tracking_linear { 1 } else { 0 }, nrm, i));
            }
        }
        if candidates.len() > opts.max_monomials {
            // Lowest tier first, then smallest norm first.
            candidates.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            for &(_, _, i) in &candidates[..candidates.len() - opts.max_monomials] {
                fold[i] = true;
            }
        }
        self.fold(&fold)
    }

    /// Fold exactly the monomials with `which[i] == true` into the remainder.
    ///
    /// # Panics
    /// If `which.len() != self.len()`.
    #[track_caller]
    pub fn fold(&self, which: &[bool]) -> Pz<N> {
        assert_eq!(which.len(), self.len(), "Pz::fold mask length");
        let w = self.words();
        let mut rows = Vec::with_capacity(self.rows.len());
        let mut coeffs = Vec::new();
        let mut center = self.center;
        let mut rem = self.rem;
        let mut shifts = 0usize;
        let mut shift_mag = abs(&self.center);
        for i in 0..self.len() {
            let g = &self.coeffs[i];
            if !which[i] {
                rows.extend_from_slice(&self.rows[i * w..(i + 1) * w]);
                coeffs.push(*g);
            } else if all_even(self.row(i)) {
                // g·x^α ∈ hull(0, g) = g/2 ± |g|/2.
                shifts += 1;
                for k in 0..N {
                    let half = 0.5 * g[k];
                    center[k] += half;
                    shift_mag[k] = add_up(shift_mag[k], half.abs());
                    rem[k] = add_up(rem[k], mul_up(0.5, g[k].abs()));
                }
            } else {
                for k in 0..N {
                    rem[k] = add_up(rem[k], g[k].abs());
                }
            }
        }
        if shifts > 0 {
            // The centre is a sum of `shifts + 1` numbers (halving may underflow).
            for k in 0..N {
                rem[k] = add_up(rem[k], dot_error_up(shift_mag[k], shifts + 1, shifts));
            }
        }
        Pz::from_parts(self.vars.clone(), center, rows, coeffs, rem)
    }
}
