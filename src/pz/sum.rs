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
        let mut acc = MonoAcc::<N>::new(w, self.len() + other.len());
        for i in 0..self.len() {
            acc.add(&ra[i * w..(i + 1) * w], self.coeffs[i]);
        }
        for i in 0..other.len() {
            acc.add(&rb[i * w..(i + 1) * w], other.coeffs[i]);
        }
        let center: [f64; N] = std::array::from_fn(|k| self.center[k] + other.center[k]);
        let mut rem = add_up_n(&self.rem, &other.rem);
        let centers_added = self.center.iter().zip(&other.center).any(|(a, b)| *a != 0.0 && *b != 0.0);
        if acc.merged || centers_added {
            // Every output coefficient is one addition of two inputs: error ≤ u(|a| + |b|).
            let mags = add_up_n(&self.abs_sum_up(), &other.abs_sum_up());
            for k in 0..N {
                rem[k] = add_up(rem[k], dot_error_up(mags[k], 1, 0));
            }
        }
        Pz::from_parts(vars, center, acc.rows, acc.coeffs, rem).prune()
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
