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

use super::coeff::{abs, norm_sq};
use super::exponent::{all_even, lane};

use super::{IndetKind, Pz};
use crate::interval::round::{add_up, add_up_nonneg, dot_error_up, mul_up_nonneg};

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

/// Is the row linear in one tracking indeterminate: a single set bit in all
/// its words, at the bottom of a tracking lane (exponent 1)?
#[inline]
fn linear_in_one_tracking(row: &[u64], tr_mask: &[u64]) -> bool {
    let mut nonzero = row.iter().zip(tr_mask).filter(|(r, _)| **r != 0);
    match (nonzero.next(), nonzero.next()) {
        (Some((&r, &m)), None) => r & (r - 1) == 0 && r & !m == 0 && r.trailing_zeros() % 8 == 0,
        _ => false,
    }
}

impl<const N: usize> Pz<N> {
    /// A PZ with fewer monomials that contains `self`.
    pub fn reduce(&self, opts: &ReduceOptions) -> Pz<N> {
        match self.fold_mask(opts) {
            Some(mask) => self.fold(&mask),
            None => self.clone(),
        }
    }

    /// [`Pz::reduce`] taking ownership (no copy when nothing is folded).
    pub fn reduce_into(self, opts: &ReduceOptions) -> Pz<N> {
        match self.fold_mask(opts) {
            Some(mask) => self.fold_into(&mask),
            None => self,
        }
    }

    /// Which monomials [`Pz::reduce`] folds (`None`: none).
    fn fold_mask(&self, opts: &ReduceOptions) -> Option<Vec<bool>> {
        let n = self.len();
        let w = self.words();
        let check_degree = opts.max_degree < super::MAX_DEGREE;
        let mut fold = vec![false; n];
        let mut kept = 0usize;
        // Each coefficient's squared norm, computed once for both tests.
        let norms: Vec<f64> = self.coeffs.iter().map(norm_sq).collect();
        for i in 0..n {
            let too_high = check_degree && (0..self.vars.len()).any(|l| lane(self.row(i), l) > opts.max_degree);
            if too_high || norms[i] < opts.threshold * opts.threshold {
                fold[i] = true;
            } else {
                kept += 1;
            }
        }
        if kept > opts.max_monomials {
            // Lanes of k indeterminates and of tracking-error indeterminates.
            let mut k_mask = vec![0u64; w];
            let mut tr_mask = vec![0u64; w];
            for (l, v) in self.vars.iter().enumerate() {
                let m = 0xffu64 << (8 * (l % super::exponent::LANES));
                if v.is_k() {
                    k_mask[l / super::exponent::LANES] |= m;
                }
                if matches!(v.kind(), IndetKind::TrackingPos | IndetKind::TrackingVel | IndetKind::TrackingAcc) {
                    tr_mask[l / super::exponent::LANES] |= m;
                }
            }
            let mut candidates: Vec<(u8, f64, u32)> = Vec::with_capacity(kept);
            for i in 0..n {
                if fold[i] {
                    continue;
                }
                let row = self.row(i);
                let k_only = row.iter().zip(&k_mask).all(|(r, m)| r & !m == 0);
                let tier = if k_only {
                    2
                } else if linear_in_one_tracking(row, &tr_mask) {
                    1
                } else {
                    0
                };
                candidates.push((tier, norms[i], i as u32));
            }
            // Lowest tier first, then smallest norm first: partition so the
            // first `kept − cap` entries are the ones to fold.
            let nfold = kept - opts.max_monomials;
            candidates.select_nth_unstable_by(nfold - 1, |a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            for &(_, _, i) in &candidates[..nfold] {
                fold[i as usize] = true;
            }
        }
        fold.iter().any(|&f| f).then_some(fold)
    }

    /// Fold exactly the monomials with `which[i] == true` into the remainder.
    ///
    /// # Panics
    /// If `which.len() != self.len()`.
    #[track_caller]
    pub fn fold(&self, which: &[bool]) -> Pz<N> {
        self.clone().fold_into(which)
    }

    /// [`Pz::fold`] in place: the kept monomials move down over the folded
    /// ones (same arithmetic in the same order, no new buffers).
    #[track_caller]
    pub(crate) fn fold_into(mut self, which: &[bool]) -> Pz<N> {
        assert_eq!(which.len(), self.len(), "Pz::fold mask length");
        let w = self.words();
        let mut center = self.center;
        let mut rem = self.rem;
        let mut shifts = 0usize;
        let mut shift_mag = abs(&self.center);
        let mut kept = 0usize;
        for i in 0..self.len() {
            let g = self.coeffs[i];
            if !which[i] {
                if kept != i {
                    self.rows.copy_within(i * w..(i + 1) * w, kept * w);
                    self.coeffs[kept] = g;
                }
                kept += 1;
            } else if all_even(&self.rows[i * w..(i + 1) * w]) {
                // g·x^α ∈ hull(0, g) = g/2 ± |g|/2.
                shifts += 1;
                for k in 0..N {
                    let half = 0.5 * g[k];
                    center[k] += half;
                    shift_mag[k] = add_up_nonneg(shift_mag[k], half.abs());
                    rem[k] = add_up_nonneg(rem[k], mul_up_nonneg(0.5, g[k].abs()));
                }
            } else {
                for k in 0..N {
                    rem[k] = add_up_nonneg(rem[k], g[k].abs());
                }
            }
        }
        if shifts > 0 {
            // The centre is a sum of `shifts + 1` numbers (halving may underflow).
            for k in 0..N {
                rem[k] = add_up(rem[k], dot_error_up(shift_mag[k], shifts + 1, shifts));
            }
        }
        self.rows.truncate(kept * w);
        self.coeffs.truncate(kept);
        Pz::from_parts(self.vars, center, self.rows, self.coeffs, rem)
    }
}
