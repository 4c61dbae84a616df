//! Interval hull of a PZ (MATH A15/A16) with the even-exponent tightening:
//! a monomial whose exponents are all even ranges over `[0, g]`, not `[-g, g]`.
//! Proof: `proofs/pz_bounds.md`.

use super::exponent::all_even;
use super::Pz;
use crate::interval::round::{add_up, add_up_nonneg, sub_down};
use crate::interval::Interval;

impl<const N: usize> Pz<N> {
    /// Upper bounds of every component over the set.
    pub fn sup(&self) -> [f64; N] {
        self.interval().map(|iv| iv.hi())
    }

    /// Lower bounds of every component over the set.
    pub fn inf(&self) -> [f64; N] {
        self.interval().map(|iv| iv.lo())
    }

    /// Componentwise enclosing intervals. The centre is never subtracted from
    /// a sum that contains it (so a large centre cannot cancel the width):
    /// `hi = c + up`, `lo = c − down` with `up, down ≥ 0` rounded up.
    pub fn interval(&self) -> [Interval; N] {
        let mut up = self.rem;
        let mut down = self.rem;
        for i in 0..self.len() {
            let g = &self.coeffs[i];
            if all_even(self.row(i)) {
                for k in 0..N {
                    if g[k] > 0.0 {
                        up[k] = add_up_nonneg(up[k], g[k]);
                    } else {
                        down[k] = add_up_nonneg(down[k], -g[k]);
                    }
                }
            } else {
                for k in 0..N {
                    up[k] = add_up_nonneg(up[k], g[k].abs());
                    down[k] = add_up_nonneg(down[k], g[k].abs());
                }
            }
        }
        std::array::from_fn(|k| Interval::from_rounded(sub_down(self.center[k], down[k]), add_up(self.center[k], up[k])))
    }
}

impl Pz<1> {
    /// The enclosing interval of a scalar PZ.
    pub fn to_interval(&self) -> Interval {
        self.interval()[0]
    }
}
