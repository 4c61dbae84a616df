//! The sparse polynomial zonotope type, its constructors and accessors.

use super::coeff::{abs, add_up_n};
use super::exponent::{lane, set_lane, words_for, MAX_DEGREE};
use super::{IndetId, IndetKind, IndetRegistry};
use crate::error::{Error, Result};
use crate::interval::round::{add_up, add_up_nonneg, sub_up};
use crate::interval::Interval;

/// `{ c + Σ_i g_i x^{α_i} + e : x ∈ [-1,1]^p, |e| ≤ r }` with coefficients in
/// `R^N` (`N = 1` scalar, `3` vector, `9` row-major 3×3 matrix).
///
/// Invariants (checked by `debug_assert` in `Pz::from_parts`): `vars` sorted
/// and unique; every exponent row non-zero, rows unique, lanes ≤ 127; every
/// coefficient finite; `rem ≥ 0` (possibly `+∞`, the whole space). No
/// operation mutates its inputs: every operation returns a new value.
#[derive(Clone, Debug, PartialEq)]
pub struct Pz<const N: usize> {
    pub(crate) vars: Vec<IndetId>,
    pub(crate) center: [f64; N],
    pub(crate) rows: Vec<u64>,
    pub(crate) coeffs: Vec<[f64; N]>,
    pub(crate) rem: [f64; N],
}

pub type PzScalar = Pz<1>;
pub type PzVec3 = Pz<3>;
pub type PzMat3 = Pz<9>;

/// How [`Pz::from_intervals`] represents an interval's width.
#[derive(Debug)]
pub enum IntervalAs<'a> {
    /// As a fresh indeterminate per component (keeps the dependency).
    Fresh(&'a mut IndetRegistry),
    /// As the independent remainder (cheapest; no dependency).
    Remainder,
}

/// A set of a PZ's indeterminates as lane masks ([`Pz::lanes_where`]).
#[derive(Clone, Debug)]
pub struct LaneMask(Vec<u64>);

/// Whether every float is finite, in a form that runs in vector lanes: for
/// a finite `x`, `x − x` is `+0`; for `±∞` or NaN it is NaN, and a NaN stays
/// NaN in a sum. (`is_finite` per entry, or-ed, ran one entry at a time.)
#[inline]
fn all_finite(xs: &[f64]) -> bool {
    let (chunks, rest) = xs.as_chunks::<4>();
    let mut acc = [0.0f64; 4];
    for c in chunks {
        for i in 0..4 {
            acc[i] += c[i] - c[i];
        }
    }
    let tail = rest.iter().fold(0.0, |a, x| a + (x - x));
    acc.into_iter().chain([tail]).all(|a| a == 0.0)
}

/// Whether every entry is `±0` (so `x == 0.0` for each): the bits without
/// the sign are zero, an integer test that needs no compare per entry.
#[inline]
fn is_zero<const N: usize>(g: &[f64; N]) -> bool {
    g.iter().fold(0u64, |a, x| a | (x.to_bits() << 1)) == 0
}

impl<const N: usize> Pz<N> {
    /// The point `c`.
    ///
    /// # Panics
    /// If `c` is not finite.
    #[track_caller]
    pub fn constant(c: [f64; N]) -> Self {
        assert!(c.iter().all(|x| x.is_finite()), "Pz::constant of non-finite {c:?}");
        Pz { vars: Vec::new(), center: c, rows: Vec::new(), coeffs: Vec::new(), rem: [0.0; N] }
    }

    /// `c + g · x_id`.
    #[track_caller]
    pub fn linear(c: [f64; N], g: [f64; N], id: IndetId) -> Self {
        Self::from_terms(c, &[(vec![(id, 1)], g)], [0.0; N]).expect("valid linear term")
    }

    /// Build from monomials given as lists of `(indeterminate, exponent)`.
    /// Equal monomials are added (exactly: the rounding of the addition is
    /// absorbed into the remainder).
    ///
    /// # Errors
    /// `Domain` if a number is not finite, `rem` is negative, an exponent
    /// exceeds [`MAX_DEGREE`], or an indeterminate repeats within a monomial.
    pub fn from_terms(center: [f64; N], terms: &[(Vec<(IndetId, u8)>, [f64; N])], rem: [f64; N]) -> Result<Self> {
        if !center.iter().all(|x| x.is_finite()) {
            return Err(Error::domain(format!("PZ centre is not finite: {center:?}")));
        }
        if !rem.iter().all(|&r| r >= 0.0) {
            return Err(Error::domain(format!("PZ remainder must be non-negative: {rem:?}")));
        }
        let mut vars: Vec<IndetId> = terms.iter().flat_map(|(m, _)| m.iter().map(|&(v, _)| v)).collect();
        vars.sort();
        vars.dedup();
        let w = words_for(vars.len());
        let mut acc = super::exponent::MonoAcc::<N>::new(w, terms.len());
        let mut abs_sum = abs(&center);
        let mut center = center;
        let mut center_merged = false;
        let mut row = vec![0u64; w];
        for (mono, g) in terms {
            if !g.iter().all(|x| x.is_finite()) {
                return Err(Error::domain(format!("PZ coefficient is not finite: {g:?}")));
            }
            row.iter_mut().for_each(|x| *x = 0);
            for &(v, e) in mono {
                if e > MAX_DEGREE {
                    return Err(Error::domain(format!("exponent {e} of {v:?} exceeds {MAX_DEGREE}")));
                }
                let l = vars.binary_search(&v).unwrap();
                if lane(&row, l) != 0 {
                    return Err(Error::domain(format!("indeterminate {v:?} repeats in one monomial")));
                }
                set_lane(&mut row, l, e);
            }
            abs_sum = add_up_n(&abs_sum, &abs(g));
            if row.iter().all(|&x| x == 0) {
                center_merged = true;
                for k in 0..N {
                    center[k] += g[k];
                }
            } else {
                acc.add(&row, *g);
            }
        }
        // Merging sums at most `terms.len() + 1` numbers per coefficient;
        // without any merge every coefficient is exact.
        let (rows, coeffs, merged) = acc.into_parts();
        let mut rem = rem;
        if merged || center_merged {
            let depth = terms.len() + 1;
            for k in 0..N {
                rem[k] = add_up(rem[k], crate::interval::round::dot_error_up(abs_sum[k], depth, 0));
            }
        }
        Ok(Pz::from_parts(vars, center, rows, coeffs, rem).prune())
    }

    /// Enclose a box: each component `[lo, hi]` becomes `mid + rad · x` with a
    /// fresh indeterminate, or `mid` with `rad` in the remainder.
    ///
    /// # Errors
    /// `Domain` if an interval is unbounded.
    pub fn from_intervals(ivs: [Interval; N], how: IntervalAs<'_>) -> Result<Self> {
        if let Some(bad) = ivs.iter().find(|iv| !iv.is_bounded()) {
            return Err(Error::domain(format!("cannot enclose the unbounded interval {bad} in a PZ")));
        }
        let center = ivs.map(|iv| iv.mid());
        let rad: [f64; N] = std::array::from_fn(|k| {
            if ivs[k].is_point() { 0.0 } else { sub_up(center[k], ivs[k].lo()).max(sub_up(ivs[k].hi(), center[k])) }
        });
        if let Some(k) = (0..N).find(|&k| !rad[k].is_finite()) {
            return Err(Error::domain(format!("interval {} is too wide to enclose in a PZ (its radius overflows)", ivs[k])));
        }
        match how {
            IntervalAs::Remainder => Ok(Pz { rem: rad, ..Pz::constant(center) }),
            IntervalAs::Fresh(reg) => {
                let mut terms = Vec::new();
                for k in 0..N {
                    if rad[k] > 0.0 {
                        let id = reg.fresh(IndetKind::Fresh, format!("interval component {k}"));
                        let mut g = [0.0; N];
                        g[k] = rad[k];
                        terms.push((vec![(id, 1)], g));
                    }
                }
                Self::from_terms(center, &terms, [0.0; N])
            }
        }
    }

    /// Assemble from raw parts. Callers inside the crate guarantee the invariants.
    pub(crate) fn from_parts(vars: Vec<IndetId>, center: [f64; N], rows: Vec<u64>, coeffs: Vec<[f64; N]>, rem: [f64; N]) -> Self {
        let p = Pz { vars, center, rows, coeffs, rem };
        debug_assert!(p.check_invariants().is_ok(), "{:?}", p.check_invariants());
        p.sanitize()
    }

    /// A coefficient that overflowed to a non-finite value is replaced by an
    /// infinite remainder in its component (sound: the whole line).
    pub(crate) fn sanitize(mut self) -> Self {
        if all_finite(self.coeffs.as_flattened()) && all_finite(&self.center) {
            return self;
        }
        for k in 0..N {
            let bad = !self.center[k].is_finite() || self.coeffs.iter().any(|g| !g[k].is_finite());
            if bad {
                self.center[k] = 0.0;
                self.rem[k] = f64::INFINITY;
                self.coeffs.iter_mut().for_each(|g| g[k] = 0.0);
            }
        }
        self
    }

    /// Drop monomials whose coefficient is exactly zero (exact, no rounding).
    pub(crate) fn prune(mut self) -> Self {
        // Count the all-zero coefficients without branching on each.
        let zeros: usize = self.coeffs.iter().map(|g| is_zero(g) as usize).sum();
        if zeros == 0 {
            return self;
        }
        let w = self.words();
        let mut rows = Vec::with_capacity(self.rows.len());
        let mut coeffs = Vec::with_capacity(self.coeffs.len());
        for (i, g) in self.coeffs.iter().enumerate() {
            if !is_zero(g) {
                rows.extend_from_slice(&self.rows[i * w..(i + 1) * w]);
                coeffs.push(*g);
            }
        }
        self.rows = rows;
        self.coeffs = coeffs;
        self
    }

    pub fn check_invariants(&self) -> Result<()> {
        if !self.vars.windows(2).all(|w| w[0] < w[1]) {
            return Err(Error::domain("PZ vars not sorted and unique"));
        }
        let w = self.words();
        if self.rows.len() != w * self.coeffs.len() {
            return Err(Error::domain("PZ rows and coefficients disagree in length"));
        }
        let mut seen = std::collections::HashSet::new();
        for i in 0..self.len() {
            let row = self.row(i);
            if row.iter().all(|&x| x == 0) {
                return Err(Error::domain("PZ has a zero exponent row"));
            }
            if (0..self.vars.len()).any(|l| lane(row, l) > MAX_DEGREE) || super::exponent::overflowed(row) {
                return Err(Error::domain("PZ exponent above the maximum degree"));
            }
            if !seen.insert(row.to_vec()) {
                return Err(Error::domain("PZ has a repeated exponent row"));
            }
        }
        if !self.rem.iter().all(|&r| r >= 0.0) {
            return Err(Error::domain("PZ remainder negative or NaN"));
        }
        Ok(())
    }

    #[inline]
    pub(crate) fn words(&self) -> usize {
        words_for(self.vars.len())
    }

    #[inline]
    pub(crate) fn row(&self, i: usize) -> &[u64] {
        let w = self.words();
        &self.rows[i * w..(i + 1) * w]
    }

    /// Number of dependent monomials (the centre not counted).
    pub fn len(&self) -> usize {
        self.coeffs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }

    pub fn center(&self) -> [f64; N] {
        self.center
    }

    pub fn remainder(&self) -> [f64; N] {
        self.rem
    }

    pub fn vars(&self) -> &[IndetId] {
        &self.vars
    }

    pub fn coeff(&self, i: usize) -> [f64; N] {
        self.coeffs[i]
    }

    /// Exponent of `vars()[l]` in monomial `i`.
    pub fn exponent(&self, i: usize, l: usize) -> u8 {
        lane(self.row(i), l)
    }

    /// Monomial `i` as `(indeterminate, exponent)` pairs with non-zero exponent.
    pub fn monomial(&self, i: usize) -> Vec<(IndetId, u8)> {
        let mut out = Vec::new();
        self.all_factors(i, |v, e| {
            out.push((v, e));
            true
        });
        out
    }

    /// The lanes of the indeterminates for which `keep` holds, for
    /// [`Pz::only_in`]: testing a monomial is then one mask per word.
    pub fn lanes_where(&self, keep: impl Fn(IndetId) -> bool) -> LaneMask {
        let mut words = vec![0u64; self.words()];
        for (l, &v) in self.vars.iter().enumerate() {
            if keep(v) {
                set_lane(&mut words, l, 0xff);
            }
        }
        LaneMask(words)
    }

    /// Whether monomial `i` has no factor outside `mask` (the constant
    /// monomial has none). `mask` must come from this PZ's
    /// [`Pz::lanes_where`].
    pub fn only_in(&self, i: usize, mask: &LaneMask) -> bool {
        debug_assert_eq!(mask.0.len(), self.words(), "only_in: a mask of another PZ");
        self.row(i).iter().zip(&mask.0).all(|(r, m)| r & !m == 0)
    }

    /// Visit the non-zero exponents of monomial `i` in the order of
    /// [`Pz::vars`], skipping zero lanes word by word, until `f` returns
    /// `false`; whether every visit returned `true`.
    pub fn all_factors(&self, i: usize, mut f: impl FnMut(IndetId, u8) -> bool) -> bool {
        for (w, &word) in self.row(i).iter().enumerate() {
            for (byte, e) in super::exponent::nonzero_lanes(word) {
                if !f(self.vars[w * super::exponent::LANES + byte], e) {
                    return false;
                }
            }
        }
        true
    }

    /// `Σ|g_i|` plus `|c|`, rounded up: the magnitude that products and
    /// rounding-error bounds scale with.
    pub(crate) fn abs_sum_up(&self) -> [f64; N] {
        // Summed in round-to-nearest, bounded once per component.
        let mut sum = abs(&self.center);
        for g in &self.coeffs {
            for k in 0..N {
                sum[k] += g[k].abs();
            }
        }
        sum.map(|s| crate::interval::round::nonneg_sum_up(s, self.coeffs.len() + 1))
    }

    /// Evaluate the polynomial part at a point (round-to-nearest; for
    /// diagnostics and optimiser use, not a bound). `x(id)` gives the value
    /// of each indeterminate.
    pub fn eval(&self, x: impl Fn(IndetId) -> f64) -> [f64; N] {
        let vals: Vec<f64> = self.vars.iter().map(|&v| x(v)).collect();
        let mut out = self.center;
        for i in 0..self.len() {
            let mut m = 1.0;
            for (l, &xv) in vals.iter().enumerate() {
                let e = self.exponent(i, l);
                if e != 0 {
                    m *= xv.powi(e as i32);
                }
            }
            for k in 0..N {
                out[k] += self.coeffs[i][k] * m;
            }
        }
        out
    }
}

impl Pz<1> {
    /// Scalar constant.
    #[track_caller]
    pub fn scalar(c: f64) -> Self {
        Pz::constant([c])
    }

    /// The polynomial `Σ_{a, b} c_{ab} x^a y^b` with interval coefficients
    /// (`coeffs[a][b] ∋ c_{ab}`) in two distinct indeterminates: each
    /// coefficient's midpoint is stored, and the radii about them go to the
    /// remainder (`|x^a y^b| ≤ 1`), so the PZ holds the polynomial of every
    /// choice of coefficients at every point. Point intervals add nothing.
    /// Proof: `proofs/pz_from_interval.md`, 4.
    ///
    /// # Errors
    /// `Domain` if `x == y`, there are no coefficients, a degree exceeds
    /// [`MAX_DEGREE`], or a coefficient is unbounded.
    pub fn from_interval_poly2<const A: usize, const B: usize>(x: IndetId, y: IndetId, coeffs: &[[Interval; B]; A]) -> Result<Self> {
        if x == y || A == 0 || B == 0 || A.max(B) > MAX_DEGREE as usize + 1 {
            return Err(Error::domain(format!("from_interval_poly2: indeterminates {x:?}, {y:?} and degrees {A}, {B}")));
        }
        if let Some(bad) = coeffs.iter().flatten().find(|iv| !iv.is_bounded()) {
            return Err(Error::domain(format!("cannot enclose the unbounded coefficient {bad} in a PZ")));
        }
        // Lanes in the order of the sorted indeterminates; distinct
        // exponent pairs give distinct rows, so nothing merges.
        let (vars, x_lane, y_lane) = if x < y { (vec![x, y], 0, 1) } else { (vec![y, x], 1, 0) };
        let (mut rows, mut terms) = (Vec::with_capacity(A * B), Vec::with_capacity(A * B));
        let mut rem = 0.0f64;
        for (a, row) in coeffs.iter().enumerate() {
            for (b, c) in row.iter().enumerate() {
                if !c.is_point() {
                    rem = add_up_nonneg(rem, c.rad());
                }
                if a + b > 0 {
                    let mut key = [0u64];
                    set_lane(&mut key, x_lane, a as u8);
                    set_lane(&mut key, y_lane, b as u8);
                    rows.push(key[0]);
                    terms.push([c.mid()]);
                }
            }
        }
        Ok(Pz::from_parts(vars, [coeffs[0][0].mid()], rows, terms, [rem]).prune())
    }

    /// `c + g · x_id`, scalar.
    #[track_caller]
    pub fn scalar_linear(c: f64, g: f64, id: IndetId) -> Self {
        Pz::linear([c], [g], id)
    }

    /// Enclose one interval (see [`Pz::from_intervals`]).
    ///
    /// # Errors
    /// `Domain` if the interval is unbounded.
    pub fn from_interval(iv: Interval, how: IntervalAs<'_>) -> Result<Self> {
        Pz::from_intervals([iv], how)
    }
}

#[cfg(test)]
mod tests {
    use super::{all_finite, is_zero};

    /// The lane forms give the per-entry tests' answers on every sign,
    /// subnormals, zeros, infinities, NaNs and random bit patterns, at every
    /// length around the chunk size and at every position of the odd entry.
    #[test]
    fn lane_tests_equal_the_per_entry_tests() {
        let special = [0.0, -0.0, f64::from_bits(1), -f64::from_bits(1), f64::MIN_POSITIVE, f64::MAX, -f64::MAX, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN, 1.0, -1.0];
        let mut next = crate::test_rng::xorshift64(0x2545_F491_4F6C_DD1D);
        let (mut checked, mut non_finite, mut zeros) = (0usize, 0usize, 0usize);
        for len in 0..12 {
            for _ in 0..2_000 {
                // Mostly finite and zero entries (a quarter all signed
                // zeros but the odd one), so both answers occur.
                let zero_fill = next() % 4 == 0;
                let mut xs: Vec<f64> = (0..len).map(|_| if zero_fill { if next() % 2 == 0 { 0.0 } else { -0.0 } } else if next() % 3 == 0 { 0.0 } else { 1.5 }).collect();
                if len > 0 {
                    let at = (next() % len as u64) as usize;
                    xs[at] = if next() % 2 == 0 { special[(next() % special.len() as u64) as usize] } else { f64::from_bits(next()) };
                }
                assert_eq!(all_finite(&xs), xs.iter().all(|x| x.is_finite()), "{xs:?}");
                non_finite += usize::from(!xs.iter().all(|x| x.is_finite()));
                if let Ok(g) = <[f64; 9]>::try_from(xs.as_slice()) {
                    assert_eq!(is_zero(&g), g.iter().all(|&x| x == 0.0), "{g:?}");
                    zeros += usize::from(is_zero(&g));
                }
                if let Ok(g) = <[f64; 3]>::try_from(xs.as_slice()) {
                    assert_eq!(is_zero(&g), g.iter().all(|&x| x == 0.0), "{g:?}");
                    zeros += usize::from(is_zero(&g));
                }
                checked += 1;
            }
        }
        assert!(checked == 24_000 && non_finite > 1_000 && zeros > 50, "{checked}, {non_finite}, {zeros}");
    }
}
