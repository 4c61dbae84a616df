//! Minkowski sum (MATH A10), difference, negation, adding a constant.
//! Proof: `proofs/pz_sum.md`.

use super::coeff::add_up_n;
use super::exponent::{remap_rows, union_vars, MonoAcc};
use super::Pz;
use crate::interval::round::{add_up, dot_error_up};
use std::ops::{Add, Neg, Sub};

impl<const N: usize> Pz<N> {
    /// `self ⊕ other`, with shared indeterminates merged (their coefficients
    /// added; each addition's rounding goes into the remainder).
    pub fn add(&self, other: &Pz<N>) -> Pz<N> {
        let vars = union_vars(&self.vars, &other.vars);
        let w = super::exponent::words_for(vars.len());
        let ra = remap_rows(&self.rows, &self.vars, &vars);
        let rb = remap_rows(&other.rows, &other.vars, &vars);
        // No row of one side can equal a row of the other when one side has
        // none, or when their indeterminates are disjoint (every row is
        // non-zero in a lane the other side lacks): the table would append
        // both sides' rows in order and merge nothing, so append them directly.
        let (rows, coeffs, merged) = if self.is_empty() || other.is_empty() || vars.len() == self.vars.len() + other.vars.len() {
            let mut rows = Vec::with_capacity(ra.len() + rb.len());
            rows.extend_from_slice(&ra);
            rows.extend_from_slice(&rb);
            (rows, [self.coeffs.as_slice(), other.coeffs.as_slice()].concat(), false)
        } else {
            merge_by_table(w, &ra, &self.coeffs, &rb, &other.coeffs)
        };
        let center: [f64; N] = std::array::from_fn(|k| self.center[k] + other.center[k]);
        let mut rem = add_up_n(&self.rem, &other.rem);
        let centers_added = self.center.iter().zip(&other.center).any(|(a, b)| *a != 0.0 && *b != 0.0);
        if merged || centers_added {
            // Every output coefficient is one addition of two inputs: error ≤ u(|a| + |b|).
            let mags = add_up_n(&self.abs_sum_up(), &other.abs_sum_up());
            for k in 0..N {
                rem[k] = add_up(rem[k], dot_error_up(mags[k], 1, 0));
            }
        }
        Pz::from_parts(vars, center, rows, coeffs, rem).prune()
    }

    /// `self ⊕ (−other)`.
    pub fn sub(&self, other: &Pz<N>) -> Pz<N> {
        self.add(&other.neg())
    }

    /// `{−p : p ∈ self}` (exact).
    pub fn neg(&self) -> Pz<N> {
        Pz {
            vars: self.vars.clone(),
            center: self.center.map(|x| -x),
            rows: self.rows.clone(),
            coeffs: self.coeffs.iter().map(|g| g.map(|x| -x)).collect(),
            rem: self.rem,
        }
    }

    /// `self + c` for a constant `c`.
    ///
    /// # Panics
    /// If `c` is not finite.
    #[track_caller]
    pub fn add_const(&self, c: [f64; N]) -> Pz<N> {
        assert!(c.iter().all(|x| x.is_finite()), "Pz::add_const of non-finite {c:?}");
        let mut out = self.clone();
        for k in 0..N {
            out.center[k] = self.center[k] + c[k];
            if self.center[k] != 0.0 && c[k] != 0.0 {
                let mag = add_up(self.center[k].abs(), c[k].abs());
                out.rem[k] = add_up(out.rem[k], dot_error_up(mag, 1, 0));
            }
        }
        out.sanitize()
    }
}

/// Both sides' monomials (rows of `w` words) through the merge table: equal
/// rows added, the others appended in order. Returns rows, coefficients and
/// whether anything was added.
fn merge_by_table<const N: usize>(w: usize, ra: &[u64], ca: &[[f64; N]], rb: &[u64], cb: &[[f64; N]]) -> (Vec<u64>, Vec<[f64; N]>, bool) {
    let mut acc = MonoAcc::<N>::new(w, ca.len() + cb.len());
    for (i, c) in ca.iter().enumerate() {
        acc.add(&ra[i * w..(i + 1) * w], *c);
    }
    for (i, c) in cb.iter().enumerate() {
        acc.add(&rb[i * w..(i + 1) * w], *c);
    }
    acc.into_parts()
}

impl<const N: usize> Add for &Pz<N> {
    type Output = Pz<N>;
    fn add(self, rhs: &Pz<N>) -> Pz<N> {
        Pz::add(self, rhs)
    }
}

impl<const N: usize> Sub for &Pz<N> {
    type Output = Pz<N>;
    fn sub(self, rhs: &Pz<N>) -> Pz<N> {
        Pz::sub(self, rhs)
    }
}

impl<const N: usize> Neg for &Pz<N> {
    type Output = Pz<N>;
    fn neg(self) -> Pz<N> {
        Pz::neg(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pz::IndetId;

    /// The direct append of `add` (one side without monomials, or disjoint
    /// indeterminates) gives the rows, coefficients and merge flag the table
    /// gives, so the sum is the same PZ float for float.
    #[test]
    fn direct_append_equals_the_table_merge() {
        let mut checked = 0;
        for seed in 0..400u64 {
            let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let mut next = || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            };
            // Two PZs over disjoint index ranges of k (0..12 and 12..24), or
            // with one of them a constant.
            let mut random_pz = |base: usize, terms: usize| -> Pz<3> {
                let terms: Vec<(Vec<(IndetId, u8)>, [f64; 3])> = (0..terms)
                    .map(|_| {
                        let a = IndetId::k(base + (next() % 12) as usize);
                        let b = IndetId::k(base + (next() % 12) as usize);
                        let e = (next() % 3) as u8 + 1;
                        let factors = if a == b { vec![(a, e)] } else { vec![(a, e), (b, 1)] };
                        (factors, std::array::from_fn(|_| (next() % 2001) as f64 / 1000.0 - 1.0))
                    })
                    .collect();
                Pz::from_terms(std::array::from_fn(|_| (next() % 7) as f64 - 3.0), &terms, [0.0, 1e-9, 0.0]).unwrap()
            };
            let a = random_pz(0, (seed % 9) as usize);
            let b = random_pz(12, (seed / 9 % 9) as usize);
            for (p, q) in [(&a, &b), (&b, &a), (&a, &Pz::constant([1.0, 0.0, -2.0])), (&Pz::constant([0.5; 3]), &b)] {
                let vars = union_vars(&p.vars, &q.vars);
                assert!(p.is_empty() || q.is_empty() || vars.len() == p.vars.len() + q.vars.len());
                let w = super::super::exponent::words_for(vars.len());
                let (ra, rb) = (remap_rows(&p.rows, &p.vars, &vars), remap_rows(&q.rows, &q.vars, &vars));
                let (rows, coeffs, merged) = merge_by_table(w, &ra, &p.coeffs, &rb, &q.coeffs);
                let sum = p.add(q);
                let table = Pz::from_parts(vars, sum.center, rows, coeffs, sum.rem).prune();
                assert!(!merged);
                assert_eq!(format!("{sum:?}"), format!("{table:?}"));
                checked += 1;
            }
        }
        assert_eq!(checked, 1600);
    }
}
