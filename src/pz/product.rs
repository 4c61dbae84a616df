//! Product of two polynomial zonotopes under any coefficient bilinear map
//! (MATH A12): scalar·scalar, scalar·vector/matrix, matrix·vector,
//! matrix·matrix, cross and dot products. Proof: `proofs/pz_product.md`.
//!
//! Every pair of monomials (the centres counted as the zero monomial) is
//! multiplied, exponents added, equal exponents merged. The remainder is
//! `B(r, r') + B(A, r') + B(r, A')` with `A = |c| + Σ|g|`, plus a bound on
//! the rounding of all coefficient arithmetic, plus the magnitude of every
//! monomial whose degree would exceed [`super::MAX_DEGREE`].

use super::coeff::{abs, add_up_n, Bilinear, Cross, Dot, MatMat, MatVec, ScalarLeft};
use super::exponent::{overflowed, remap_rows, union_vars, words_for, MonoAcc};
use super::Pz;
use crate::interval::round::{add_up, dot_error_up};

/// `{B(p, q) : p ∈ P, q ∈ Q}` for the bilinear map `Op`, where `P` and `Q`
/// are evaluated at the same point of their shared indeterminates.
pub fn product<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>>(p: &Pz<A>, q: &Pz<B>) -> Pz<O> {
    let vars = union_vars(&p.vars, &q.vars);
    let w = words_for(vars.len());
    let rp = remap_rows(&p.rows, &p.vars, &vars);
    let rq = remap_rows(&q.rows, &q.vars, &vars);
    let (np, nq) = (p.len(), q.len());

    let mut acc = MonoAcc::<O>::new(w, np * nq + np + nq);
    let mut folded = [0.0f64; O];
    // Centre × centre, centre × monomials, monomials × centre.
    let center = Op::apply(&p.center, &q.center);
    for j in 0..nq {
        acc.add(&rq[j * w..(j + 1) * w], Op::apply(&p.center, &q.coeffs[j]));
    }
    for i in 0..np {
        acc.add(&rp[i * w..(i + 1) * w], Op::apply(&p.coeffs[i], &q.center));
    }
    // Monomials × monomials.
    if w == 1 {
        for i in 0..np {
            let (ri, gi) = (rp[i], &p.coeffs[i]);
            for j in 0..nq {
                let key = ri + rq[j];
                if key & 0x8080_8080_8080_8080 != 0 {
                    folded = add_up_n(&folded, &Op::apply_abs_up(&abs(gi), &abs(&q.coeffs[j])));
                } else {
                    acc.add1(key, Op::apply(gi, &q.coeffs[j]));
                }
            }
        }
    } else {
        let mut key = vec![0u64; w];
        for i in 0..np {
            let ri = &rp[i * w..(i + 1) * w];
            for j in 0..nq {
                let rj = &rq[j * w..(j + 1) * w];
                for t in 0..w {
                    key[t] = ri[t] + rj[t];
                }
                if overflowed(&key) {
                    folded = add_up_n(&folded, &Op::apply_abs_up(&abs(&p.coeffs[i]), &abs(&q.coeffs[j])));
                } else {
                    acc.add(&key, Op::apply(&p.coeffs[i], &q.coeffs[j]));
                }
            }
        }
    }

    let ap = p.abs_sum_up();
    let aq = q.abs_sum_up();
    let rr = Op::apply_abs_up(&p.rem, &q.rem);
    let ar = Op::apply_abs_up(&ap, &q.rem);
    let ra = Op::apply_abs_up(&p.rem, &aq);
    // Each output coefficient sums at most `TERMS` products per pair over at
    // most `min(np, nq) + 1` pairs (for a fixed output exponent and a fixed
    // left monomial the right one is unique).
    let depth = Op::TERMS * (np.min(nq) + 1);
    let products = Op::TERMS * (np + 1) * (nq + 1);
    let mags = Op::apply_abs_up(&ap, &aq);
    let rem: [f64; O] = std::array::from_fn(|k| {
        let set = add_up(add_up(rr[k], ar[k]), ra[k]);
        add_up(add_up(set, folded[k]), dot_error_up(mags[k], depth, products))
    });
    Pz::from_parts(vars, center, acc.rows, acc.coeffs, rem).prune()
}

impl Pz<1> {
    /// Scalar product `{p q}`.
    pub fn mul(&self, q: &Pz<1>) -> Pz<1> {
        product::<1, 1, 1, ScalarLeft>(self, q)
    }

    /// Square `{p²}` (as `self · self`; shared indeterminates stay correlated).
    pub fn sqr(&self) -> Pz<1> {
        self.mul(self)
    }

    /// Integer power by repeated products.
    pub fn powi(&self, n: u32) -> Pz<1> {
        match n {
            0 => Pz::scalar(1.0),
            _ => (1..n).fold(self.clone(), |acc, _| acc.mul(self)),
        }
    }

    /// Scalar PZ times a vector or matrix PZ.
    pub fn mul_coeffs<const N: usize>(&self, q: &Pz<N>) -> Pz<N>
    where
        ScalarLeft: Bilinear<1, N, N>,
    {
        product::<1, N, N, ScalarLeft>(self, q)
    }
}

impl Pz<9> {
    /// Matrix PZ times vector PZ.
    pub fn mul_vec(&self, v: &Pz<3>) -> Pz<3> {
        product::<9, 3, 3, MatVec>(self, v)
    }

    /// Matrix PZ times matrix PZ.
    pub fn mul_mat(&self, m: &Pz<9>) -> Pz<9> {
        product::<9, 9, 9, MatMat>(self, m)
    }
}

impl Pz<3> {
    /// Cross product `{a × b}` (MATH A13).
    pub fn cross(&self, b: &Pz<3>) -> Pz<3> {
        product::<3, 3, 3, Cross>(self, b)
    }

    /// Dot product `{a · b}`.
    pub fn dot(&self, b: &Pz<3>) -> Pz<1> {
        product::<3, 3, 1, Dot>(self, b)
    }
}

impl std::ops::Mul for &Pz<1> {
    type Output = Pz<1>;
    fn mul(self, rhs: &Pz<1>) -> Pz<1> {
        Pz::<1>::mul(self, rhs)
    }
}
