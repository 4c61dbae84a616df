//! Restriction to a sub-range of one indeterminate, re-parametrised over
//! `[-1, 1]`: `x_v = c + d·x'_v` with `c = (lo + hi)/2`, `d = (hi − lo)/2`.
//! A set computed over a long time interval, with the interval's time
//! indeterminate kept, splits this way into the sets of its parts without a
//! second computation. Not a formula of MATH.md; proof: `proofs/pz_restrict.md`.

use super::exponent::{lane, set_lane, MonoAcc};
use super::{IndetId, Pz};
use crate::error::{Error, Result};
use crate::interval::round::{add_up_nonneg, mul_up_nonneg, DotError};
use crate::interval::Interval;

impl<const N: usize> Pz<N> {
    /// `{p(x) + e : x ∈ [-1, 1]^m, x_v ∈ [lo, hi], |e| ≤ r}`, written over a
    /// new `x'_v ∈ [-1, 1]` (the same indeterminate id). Every other set that
    /// shares `v` must be restricted to the same range to stay correlated
    /// with this one. A `v` that does not occur leaves the set unchanged.
    ///
    /// Each monomial `g x_v^a y` expands binomially into
    /// `Σ_b g C(a, b) c^(a−b) d^b x'_v^b y`; the coefficients of equal
    /// exponents are summed in floats, and the factors' radii and the sums'
    /// rounding go to the remainder (`|x'^β| ≤ 1`).
    ///
    /// # Errors
    /// `Domain` unless `−1 ≤ lo ≤ hi ≤ 1` (NaN included).
    pub fn restrict(&self, v: IndetId, lo: f64, hi: f64) -> Result<Pz<N>> {
        Ok(self.restrict_many(v, &[(lo, hi)])?.pop().expect("one range, one set"))
    }

    /// [`Pz::restrict`] to each of several ranges, each result the same
    /// floats as its own `restrict`: which output monomial every expanded
    /// term goes to, and the per-degree sums of the coefficients' magnitudes
    /// that bound the errors, do not depend on the range, so they are found
    /// once for all of them.
    ///
    /// # Errors
    /// As [`Pz::restrict`], for the first range that is not a sub-range of `[−1, 1]`.
    pub fn restrict_many(&self, v: IndetId, ranges: &[(f64, f64)]) -> Result<Vec<Pz<N>>> {
        if let Some((lo, hi)) = ranges.iter().find(|(lo, hi)| !(-1.0 <= *lo && lo <= hi && *hi <= 1.0)) {
            return Err(Error::domain(format!("restriction of {v:?} to [{lo}, {hi}]: need -1 <= lo <= hi <= 1")));
        }
        let Some(l) = self.vars.iter().position(|u| *u == v) else {
            return Ok(ranges.iter().map(|_| self.clone()).collect());
        };
        let max_a = (0..self.len()).map(|i| lane(self.row(i), l)).max().unwrap_or(0) as usize;

        // Where each expanded term `(i, b)` goes, in order: the centre
        // (`None`) or an output entry, and whether it is the entry's first
        // term (first arrivals set the order, as one table would).
        let w = self.words();
        let max_rows: usize = (0..self.len()).map(|i| lane(self.row(i), l) as usize + 1).sum();
        let mut table = MonoAcc::<0>::new(w, max_rows);
        let mut targets: Vec<Option<(u32, bool)>> = Vec::with_capacity(max_rows);
        // Per degree `a`, `Σ |g|` over the monomials of that degree in `v`
        // (upward): the error terms are then one product per degree.
        let mut by_degree = vec![[0.0f64; N]; max_a + 1];
        let mut key = vec![0u64; w];
        for i in 0..self.len() {
            let row = self.row(i);
            let a = lane(row, l) as usize;
            let g = self.coeffs[i];
            for k in 0..N {
                by_degree[a][k] = add_up_nonneg(by_degree[a][k], g[k].abs());
            }
            for b in 0..=a {
                key.copy_from_slice(row);
                set_lane(&mut key, l, b as u8);
                targets.push(if key.iter().all(|&x| x == 0) { None } else { Some(table.index_of(&key)) });
            }
        }
        let (rows, _, _) = table.into_parts();
        ranges.iter().map(|&(lo, hi)| Ok(self.restricted_with(l, lo, hi, &by_degree, &targets, &rows))).collect()
    }

    /// One range of [`Pz::restrict_many`], from its range-independent parts:
    /// `by_degree` has one entry per degree up to the largest, `targets` one
    /// per expanded term, `rows` the output rows.
    fn restricted_with(&self, l: usize, lo: f64, hi: f64, by_degree: &[[f64; N]], targets: &[Option<(u32, bool)>], rows: &[u64]) -> Pz<N> {
        let max_a = by_degree.len() - 1;
        let entries = rows.len() / self.words();
        // Enclosures of the exact c and d (a sum or difference of two floats
        // may round; halving a float is exact unless it underflows).
        let (plo, phi) = (Interval::point(lo), Interval::point(hi));
        let c = (plo + phi) * Interval::point(0.5);
        let d = (phi - plo) * Interval::point(0.5);
        // factors[a][b] ∋ C(a, b) c^(a−b) d^b, by Pascal's rule on the
        // polynomials (c + d y)^a: each row from the previous by one product.
        let mut factors: Vec<Vec<Interval>> = vec![vec![Interval::ONE]];
        for a in 1..=max_a {
            let prev = &factors[a - 1];
            let row: Vec<Interval> = (0..=a)
                .map(|b| {
                    let from_c = if b < a { prev[b] * c } else { Interval::ZERO };
                    let from_d = if b > 0 { prev[b - 1] * d } else { Interval::ZERO };
                    from_c + from_d
                })
                .collect();
            factors.push(row);
        }
        // Each factor as a float and the bound on its distance from the
        // exact one; per degree `a` the sums over `b` of `|f|` and of that
        // bound, times the degree's `Σ |g|`.
        let mids: Vec<Vec<f64>> = factors.iter().map(|row| row.iter().map(|f| f.mid()).collect()).collect();
        let sum_up = |row: &[Interval], of: fn(Interval) -> f64| row.iter().fold(0.0, |acc, &f| add_up_nonneg(acc, of(f)));
        let mut mags = self.center.map(f64::abs);
        let mut rad_err = [0.0f64; N];
        for (a, row) in factors.iter().enumerate() {
            let (abs_sum, rad_sum) = (sum_up(row, |f| f.mid().abs()), sum_up(row, Interval::rad));
            for k in 0..N {
                mags[k] = add_up_nonneg(mags[k], mul_up_nonneg(by_degree[a][k], abs_sum));
                rad_err[k] = add_up_nonneg(rad_err[k], mul_up_nonneg(by_degree[a][k], rad_sum));
            }
        }

        // The sums are plain floats, in the order the terms arrive; their
        // errors are bounded in aggregate below.
        let mut center = self.center;
        // Every entry's first term is written, the later ones added, in the
        // order they arrive. Entries are numbered in the order of their first
        // terms, so each first term is the next entry: it is pushed, and the
        // coefficients are not zeroed first (`reports/bench/reach.md`).
        let mut coeffs: Vec<[f64; N]> = Vec::with_capacity(entries);
        let mut next = targets.iter();
        for (i, g) in self.coeffs.iter().enumerate() {
            let a = lane(self.row(i), l) as usize;
            // `zip` asks `next` only while `mids[a]` has a factor, so a
            // short list must be refused here, not passed over.
            assert!(next.len() >= mids[a].len(), "restriction: one target per expanded term");
            for (&f, target) in mids[a].iter().zip(next.by_ref()) {
                match *target {
                    None => (0..N).for_each(|k| center[k] += g[k] * f),
                    Some((e, true)) => {
                        debug_assert_eq!(e as usize, coeffs.len(), "entries numbered by first arrival");
                        coeffs.push(std::array::from_fn(|k| g[k] * f));
                    }
                    Some((e, false)) => {
                        let out = &mut coeffs[e as usize];
                        (0..N).for_each(|k| out[k] += g[k] * f);
                    }
                }
            }
        }
        assert!(next.next().is_none(), "restriction: one target per expanded term");
        assert_eq!(coeffs.len(), entries, "restriction: every output entry has a first term");
        // An output sums at most `max_a + 1` terms from monomials that differ
        // only in lane `v`, one product each, and the centre also the old
        // centre: every term goes through at most `max_a + 3` operations.
        let products: usize = targets.len();
        let error = DotError::new(max_a + 3, products);
        let rem: [f64; N] = std::array::from_fn(|k| add_up_nonneg(add_up_nonneg(self.rem[k], rad_err[k]), error.of(mags[k])));
        Pz::from_parts(self.vars.clone(), center, rows.to_vec(), coeffs, rem).prune()
    }
}
