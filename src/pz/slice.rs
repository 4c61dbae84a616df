//! Slicing (MATH A14): substitute values `σ ∈ [-1, 1]` for some
//! indeterminates. `slice_k` slices every trajectory parameter and also
//! returns the gradient of the sliced centre with respect to `k`.
//! Proof: `proofs/pz_slice.md`.

use super::exponent::{lane, set_lane, words_for, MonoAcc};
use super::{IndetId, Pz};
use crate::error::{Error, Result};
use crate::interval::round::{add_up, DotError};

/// Result of [`Pz::slice_k`].
#[derive(Clone, Debug)]
pub struct SliceK<const N: usize> {
    /// The PZ with every `k` indeterminate replaced by its value.
    pub sliced: Pz<N>,
    /// `∂ centre / ∂ k_j` for each `j` of the given values (round-to-nearest;
    /// a derivative for the optimiser, not a bound).
    pub grad: Vec<[f64; N]>,
}

impl<const N: usize> Pz<N> {
    /// `{p(x) : x_v = σ_v for the given (v, σ_v)}`; other indeterminates stay.
    /// Indeterminates that do not occur are ignored.
    ///
    /// # Errors
    /// `Domain` if a value is outside `[-1, 1]` or NaN.
    pub fn slice(&self, values: &[(IndetId, f64)]) -> Result<Pz<N>> {
        for &(v, s) in values {
            if !(-1.0..=1.0).contains(&s) {
                return Err(Error::domain(format!("slice value {s} for {v:?} is outside [-1, 1]")));
            }
        }
        // For each lane of the current layout: the value it is sliced at, if any.
        let sliced: Vec<Option<f64>> = self.vars.iter().map(|v| values.iter().find(|(u, _)| u == v).map(|&(_, s)| s)).collect();
        if sliced.iter().all(Option::is_none) {
            return Ok(self.clone());
        }
        let keep: Vec<usize> = (0..self.vars.len()).filter(|&l| sliced[l].is_none()).collect();
        let vars: Vec<IndetId> = keep.iter().map(|&l| self.vars[l]).collect();
        let w = words_for(vars.len());
        let mut acc = MonoAcc::<N>::new(w, self.len());
        let mut center = self.center;
        let mut key = vec![0u64; w];
        let mut max_degree = 0usize;
        for i in 0..self.len() {
            let row = self.row(i);
            // Multiply the coefficient by σ once per unit of exponent, so the
            // computed term is one chain of `degree` multiplications by |σ| ≤ 1.
            let mut g = self.coeffs[i];
            let mut degree = 0usize;
            for (l, s) in sliced.iter().enumerate() {
                if let Some(s) = *s {
                    for _ in 0..lane(row, l) {
                        g = g.map(|x| x * s);
                    }
                    degree += lane(row, l) as usize;
                }
            }
            max_degree = max_degree.max(degree);
            key.iter_mut().for_each(|x| *x = 0);
            for (nl, &l) in keep.iter().enumerate() {
                set_lane(&mut key, nl, lane(row, l));
            }
            if key.iter().all(|&x| x == 0) {
                for k in 0..N {
                    center[k] += g[k];
                }
            } else {
                acc.add(&key, g);
            }
        }
        // Each term is a chain of at most `max_degree` multiplications, then at
        // most `len + 1` terms are summed; |σ| ≤ 1, so Σ|terms| ≤ |c| + Σ|g|.
        // Underflow errors of a chain are not amplified (each later factor has
        // magnitude ≤ 1 + u); the factor 2 covers (1 + u)^degree.
        let a = self.abs_sum_up();
        let depth = max_degree + self.len() + 1;
        let products = 2 * max_degree * (self.len() + 1);
        let error = DotError::new(depth, products);
        let rem = std::array::from_fn(|k| add_up(self.rem[k], error.of(a[k])));
        let (rows, coeffs, _) = acc.into_parts();
        Ok(Pz::from_parts(vars, center, rows, coeffs, rem).prune())
    }

    /// Slice every `k_j` at `k[j]` and return the gradient of the sliced
    /// centre with respect to `k`.
    ///
    /// # Errors
    /// `Domain` if a value is outside `[-1, 1]`.
    pub fn slice_k(&self, k: &[f64]) -> Result<SliceK<N>> {
        let values: Vec<(IndetId, f64)> = k.iter().enumerate().map(|(j, &s)| (IndetId::k(j), s)).collect();
        let sliced = self.slice(&values)?;
        let mut grad = vec![[0.0; N]; k.len()];
        // Only monomials in k alone reach the centre.
        for i in 0..self.len() {
            let mono = self.monomial(i);
            if !mono.iter().all(|(v, _)| v.is_k() && (v.index() as usize) < k.len()) {
                continue;
            }
            for (d, &(vd, ed)) in mono.iter().enumerate() {
                let mut f = ed as f64 * k[vd.index() as usize].powi(ed as i32 - 1);
                for (o, &(vo, eo)) in mono.iter().enumerate() {
                    if o != d {
                        f *= k[vo.index() as usize].powi(eo as i32);
                    }
                }
                let gj = &mut grad[vd.index() as usize];
                for c in 0..N {
                    gj[c] += self.coeffs[i][c] * f;
                }
            }
        }
        Ok(SliceK { sliced, grad })
    }
}
