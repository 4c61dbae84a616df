//! One monomial basis for many polynomials in `k`.
//!
//! The swept boxes of one planning iteration have about a thousand centre
//! polynomials, but together they use only a few dozen distinct monomials
//! (62 on the benchmark's start with 10 obstacles near the arm). Forming
//! each power product once per `k`, in a table shared by every polynomial,
//! leaves one multiply-add per term.
//!
//! Floating point, for the optimiser only. Each value is the float of
//! [`KPoly::eval_pw`](crate::constraints::KPoly::eval_pw): a monomial's
//! value is formed by the same [`PowTable::monomial`], and the terms are
//! added in the polynomial's own order. The sound bounds never use this.

use std::collections::HashMap;

use crate::constraints::word_hash::BuildWordHasher;
use crate::constraints::{KPoly, PowTable};

/// The distinct monomials `Π k_j^e` of a family of polynomials.
#[derive(Clone, Debug, Default)]
pub struct MonomialBasis {
    /// Factors of monomial `i` at `factors[starts[i]..starts[i + 1]]`.
    starts: Vec<u32>,
    factors: Vec<(u16, u8)>,
}

/// `C` polynomials over the monomials of a [`MonomialBasis`], stored one
/// after the other: polynomial `c`'s terms are `ends[c − 1]..ends[c]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BasisPolys<const C: usize> {
    constant: [f64; C],
    ends: [u32; C],
    /// Per term: the basis index of its monomial.
    monomial: Vec<u32>,
    coeffs: Vec<f64>,
}

/// Builds a [`MonomialBasis`], giving each distinct monomial one index.
#[derive(Debug)]
pub struct BasisBuilder {
    basis: MonomialBasis,
    /// Monomials of at most four factors with `j < 255`, packed into one
    /// word (each factor `(j + 1, e)` in 16 bits, so no two differ only in
    /// their length); the others by their factors.
    short: HashMap<u64, u32, BuildWordHasher>,
    long: HashMap<Vec<(u16, u8)>, u32, BuildWordHasher>,
}

/// `C` polynomials with their coefficients laid out as in [`BasisPolys`] and
/// their monomials keyed but not yet given basis indices: everything of
/// [`BasisBuilder::rebase`] that needs no builder, so that many families can
/// be prepared in parallel and then interned in order
/// ([`BasisBuilder::intern_all`]).
#[derive(Clone, Debug)]
pub struct UninternedPolys<const C: usize> {
    /// `monomial` is empty until interned.
    polys: BasisPolys<C>,
    keys: Vec<MonomialKey>,
}

#[derive(Clone, Debug)]
enum MonomialKey {
    Short(u64),
    Long(Vec<(u16, u8)>),
}

impl<const C: usize> UninternedPolys<C> {
    pub fn new(polys: [&KPoly; C]) -> Self {
        let terms: usize = polys.iter().map(|p| p.len()).sum();
        let mut out = BasisPolys { constant: polys.map(|p| p.constant), ends: [0; C], monomial: Vec::new(), coeffs: Vec::with_capacity(terms) };
        let mut keys = Vec::with_capacity(terms);
        for (c, p) in polys.into_iter().enumerate() {
            for (factors, g) in p.terms() {
                keys.push(packed(factors).map_or_else(|| MonomialKey::Long(factors.to_vec()), MonomialKey::Short));
                out.coeffs.push(g);
            }
            out.ends[c] = u32::try_from(out.coeffs.len()).expect("BasisPolys: more than 2^32 terms");
        }
        UninternedPolys { polys: out, keys }
    }
}

fn packed(factors: &[(u16, u8)]) -> Option<u64> {
    if factors.len() > 4 {
        return None;
    }
    factors.iter().enumerate().try_fold(0u64, |key, (i, &(j, e))| (j < 255).then(|| key | ((((j as u64 + 1) << 8) | e as u64) << (16 * i))))
}

impl Default for BasisBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl BasisBuilder {
    pub fn new() -> Self {
        BasisBuilder { basis: MonomialBasis { starts: vec![0], factors: Vec::new() }, short: HashMap::default(), long: HashMap::default() }
    }

    /// The index of the monomial with these factors (in this order), added
    /// if it is new. The same factors in another order are another monomial
    /// here, since their product may round differently.
    pub fn intern(&mut self, factors: &[(u16, u8)]) -> u32 {
        match packed(factors) {
            Some(key) => self.intern_short(key),
            None => self.intern_long(factors),
        }
    }

    /// [`BasisBuilder::intern`] of the monomial packed into `key`.
    fn intern_short(&mut self, key: u64) -> u32 {
        let next = self.next_index();
        let i = *self.short.entry(key).or_insert(next);
        if i == next {
            // Each factor is a non-zero 16-bit lane, lowest first.
            let lanes = (0..4).map(|l| (key >> (16 * l)) as u16).take_while(|&lane| lane != 0);
            self.basis.factors.extend(lanes.map(|lane| ((lane >> 8) - 1, lane as u8)));
            self.basis.starts.push(self.basis.factors.len() as u32);
        }
        i
    }

    fn intern_long(&mut self, factors: &[(u16, u8)]) -> u32 {
        let next = self.next_index();
        let i = *self.long.entry(factors.to_vec()).or_insert(next);
        if i == next {
            self.basis.factors.extend_from_slice(factors);
            self.basis.starts.push(self.basis.factors.len() as u32);
        }
        i
    }

    fn next_index(&self) -> u32 {
        u32::try_from(self.basis.len()).expect("MonomialBasis: more than 2^32 monomials")
    }

    /// The polynomials `polys` over this basis (their monomials interned).
    pub fn rebase<const C: usize>(&mut self, polys: [&KPoly; C]) -> BasisPolys<C> {
        self.intern_all(UninternedPolys::new(polys))
    }

    /// The polynomials over this basis, from [`UninternedPolys`]: the same
    /// as [`BasisBuilder::rebase`] of the polynomials they were made from.
    pub fn intern_all<const C: usize>(&mut self, polys: UninternedPolys<C>) -> BasisPolys<C> {
        let UninternedPolys { mut polys, keys } = polys;
        polys.monomial = keys
            .iter()
            .map(|key| match key {
                MonomialKey::Short(key) => self.intern_short(*key),
                MonomialKey::Long(factors) => self.intern_long(factors),
            })
            .collect();
        polys
    }

    pub fn finish(self) -> MonomialBasis {
        self.basis
    }
}

impl MonomialBasis {
    pub fn len(&self) -> usize {
        self.starts.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every monomial's value at the table's `k` ([`PowTable::monomial`]).
    pub fn values(&self, pw: &PowTable) -> Vec<f64> {
        self.starts.windows(2).map(|w| pw.monomial(&self.factors[w[0] as usize..w[1] as usize])).collect()
    }
}

impl<const C: usize> BasisPolys<C> {
    /// Number of terms, over all `C` polynomials.
    pub fn len(&self) -> usize {
        self.monomial.len()
    }

    pub fn is_empty(&self) -> bool {
        self.monomial.is_empty()
    }

    /// The `C` values, from the basis's values at `k`: each polynomial's
    /// terms added in its own order, the float of its `eval_pw`.
    ///
    /// # Panics
    /// If `values` is shorter than the basis these polynomials were
    /// rebased on.
    pub fn eval(&self, values: &[f64]) -> [f64; C] {
        let starts: [usize; C] = std::array::from_fn(|c| if c == 0 { 0 } else { self.ends[c - 1] as usize });
        sum_terms(self.constant, starts, self.ends.map(|e| e as usize), &self.monomial, &self.coeffs, values)
    }
}

/// Many [`BasisPolys`] back to back in one allocation, so that evaluating
/// all of them in order reads memory front to back.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BasisPolysList<const C: usize> {
    constant: Vec<[f64; C]>,
    /// Per entry, the end of each polynomial's terms in `monomial`/`coeffs`.
    ends: Vec<[u32; C]>,
    monomial: Vec<u32>,
    coeffs: Vec<f64>,
}

impl<const C: usize> BasisPolysList<C> {
    /// Appends a copy of `polys` as the next entry.
    pub fn push(&mut self, polys: &BasisPolys<C>) {
        let offset = u32::try_from(self.coeffs.len()).expect("BasisPolysList: more than 2^32 terms");
        self.constant.push(polys.constant);
        self.ends.push(polys.ends.map(|e| offset.checked_add(e).expect("BasisPolysList: more than 2^32 terms")));
        self.monomial.extend_from_slice(&polys.monomial);
        self.coeffs.extend_from_slice(&polys.coeffs);
    }

    pub fn len(&self) -> usize {
        self.constant.len()
    }

    pub fn is_empty(&self) -> bool {
        self.constant.is_empty()
    }

    /// Entry `i`'s values: the floats of its [`BasisPolys::eval`].
    ///
    /// # Panics
    /// If `i` is out of range or `values` is shorter than the basis.
    pub fn eval(&self, i: usize, values: &[f64]) -> [f64; C] {
        let begin = if i == 0 { 0 } else { self.ends[i - 1][C - 1] as usize };
        let ends = self.ends[i].map(|e| e as usize);
        let starts: [usize; C] = std::array::from_fn(|c| if c == 0 { begin } else { ends[c - 1] });
        sum_terms(self.constant[i], starts, ends, &self.monomial, &self.coeffs, values)
    }
}

/// `constant[c] + Σ coeffs[t] · values[monomial[t]]` over `t ∈ starts[c]..ends[c]`,
/// added in that order for each `c`. The `C` sums step side by side: each is
/// a chain of dependent additions, and interleaving them lets one's addition
/// run while another's waits.
#[inline]
fn sum_terms<const C: usize>(constant: [f64; C], starts: [usize; C], ends: [usize; C], monomial: &[u32], coeffs: &[f64], values: &[f64]) -> [f64; C] {
    let mut acc = constant;
    let common = (0..C).map(|c| ends[c] - starts[c]).min().unwrap_or(0);
    let heads: [(&[u32], &[f64]); C] = std::array::from_fn(|c| (&monomial[starts[c]..starts[c] + common], &coeffs[starts[c]..starts[c] + common]));
    for i in 0..common {
        for (a, (m, g)) in acc.iter_mut().zip(&heads) {
            *a += g[i] * values[m[i] as usize];
        }
    }
    for c in 0..C {
        let tail = starts[c] + common..ends[c];
        for (&m, &g) in monomial[tail.clone()].iter().zip(&coeffs[tail]) {
            acc[c] += g * values[m as usize];
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_keys_are_distinct_and_long_monomials_are_interned_too() {
        let monomials: Vec<Vec<(u16, u8)>> = vec![
            vec![],
            vec![(0, 1)],
            vec![(0, 1), (1, 1)],
            vec![(1, 1), (0, 1)],
            vec![(0, 2)],
            vec![(0, 1), (0, 1)],
            vec![(254, 255)],
            vec![(255, 1)],
            vec![(0, 1), (1, 1), (2, 1), (3, 1)],
            vec![(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)],
            vec![(0, 0)],
        ];
        let mut b = BasisBuilder::default();
        let first: Vec<u32> = monomials.iter().map(|m| b.intern(m)).collect();
        let again: Vec<u32> = monomials.iter().map(|m| b.intern(m)).collect();
        assert_eq!(first, (0..monomials.len() as u32).collect::<Vec<_>>(), "every monomial is new the first time");
        assert_eq!(again, first, "and found the second time");
        assert!(packed(&monomials[7]).is_none() && packed(&monomials[9]).is_none() && packed(&monomials[8]).is_some());
        // The basis holds each monomial's factors as given (the short ones
        // unpacked from their keys).
        let basis = b.finish();
        assert_eq!(basis.len(), monomials.len());
        for (i, m) in monomials.iter().enumerate() {
            assert_eq!(&basis.factors[basis.starts[i] as usize..basis.starts[i + 1] as usize], &m[..], "monomial {i}");
        }
        // Values: 1.0 times each power in factor order.
        let mut b = BasisBuilder::new();
        for i in [0, 2, 4, 5, 9] {
            b.intern(&monomials[i]);
        }
        let pw = PowTable::new(&[0.5, -2.0, 3.0, 0.25, 1.5]);
        let v = b.finish().values(&pw);
        assert_eq!(v[..4], [1.0, 0.5 * -2.0, 0.25, 0.25]);
        assert_eq!(v[4], 0.5 * -2.0 * 3.0 * 0.25 * 1.5);
    }
}
