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
use crate::interval::round::{add_up, nonneg_sum_up, DotError};

/// `{B(p, q) : p ∈ P, q ∈ Q}` for the bilinear map `Op`, where `P` and `Q`
/// are evaluated at the same point of their shared indeterminates.
pub fn product<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>>(p: &Pz<A>, q: &Pz<B>) -> Pz<O> {
    product_with_cutoff::<A, B, O, Op>(p, q, 0.0)
}

fn max_abs<const N: usize>(c: &[f64; N]) -> f64 {
    c.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// As [`product`], but every pair of monomials whose product is certainly
/// smaller than `rel_cutoff` times the largest pair's (entrywise bound
/// `TERMS · max|g| · max|h|`) is not formed: its magnitude
/// `B_abs(|g|, |h|)` goes straight into the remainder (sound: `|x^α| ≤ 1`).
/// Monomials of `q` are visited in decreasing magnitude, so the skipped tail of
/// each row is bounded in O(1) with suffix sums (bilinearity of `B_abs`).
pub fn product_with_cutoff<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>>(p: &Pz<A>, q: &Pz<B>, rel_cutoff: f64) -> Pz<O> {
    if rel_cutoff <= 0.0 || p.len() * q.len() < 1024 {
        return product_full::<A, B, O, Op>(p, q);
    }
    // Each of q's magnitudes is computed once: for its largest and its order.
    let unsorted: Vec<f64> = q.coeffs.iter().map(max_abs).collect();
    let mp = p.coeffs.iter().map(max_abs).fold(max_abs(&p.center), f64::max);
    let mq = unsorted.iter().copied().fold(max_abs(&q.center), f64::max);
    let cutoff = rel_cutoff * Op::TERMS as f64 * mp * mq;
    // Order q's monomials by decreasing magnitude (a permutation: exact).
    let mut order: Vec<usize> = (0..q.len()).collect();
    order.sort_unstable_by(|&a, &b| unsorted[b].total_cmp(&unsorted[a]));
    let wq = q.words();
    let mut rows = Vec::with_capacity(q.rows.len());
    let mut coeffs = Vec::with_capacity(q.len());
    for &j in &order {
        rows.extend_from_slice(&q.rows[j * wq..(j + 1) * wq]);
        coeffs.push(q.coeffs[j]);
    }
    let qs = Pz { vars: q.vars.clone(), center: q.center, rows, coeffs, rem: q.rem };
    // Suffix sums of |h_j| (rounded up) and the cut position for each row of p.
    let mut suffix = vec![[0.0f64; B]; qs.len() + 1];
    for j in (0..qs.len()).rev() {
        suffix[j] = add_up_n(&suffix[j + 1], &abs(&qs.coeffs[j]));
    }
    let mags: Vec<f64> = order.iter().map(|&j| unsorted[j]).collect();
    let cut: Vec<usize> = p
        .coeffs
        .iter()
        .map(|g| {
            let mg = max_abs(g) * Op::TERMS as f64;
            // First j whose pair bound falls below the cutoff (mags decrease).
            mags.partition_point(|&mh| mg * mh * (1.0 + 1e-12) >= cutoff)
        })
        .collect();
    // Rows with the same cut share one bound, by bilinearity:
    // Σ_{i: cut_i = c} B_abs(|g_i|, S_c) = B_abs(Σ_i |g_i|, S_c). The row sums
    // run in round-to-nearest, bounded once per cut ([`nonneg_sum_up`]), so a
    // matrix kernel's bound runs once per distinct cut, not once per row.
    let mut rows_at_cut = vec![([0.0f64; A], 0usize); qs.len()];
    for (g, &c) in p.coeffs.iter().zip(&cut) {
        if let Some((sum, count)) = rows_at_cut.get_mut(c) {
            for (s, x) in sum.iter_mut().zip(g) {
                *s += x.abs();
            }
            *count += 1;
        }
    }
    let mut folded = [0.0f64; O];
    for (c, (sum, count)) in rows_at_cut.iter().enumerate().filter(|(_, (_, count))| *count > 0) {
        folded = add_up_n(&folded, &Op::apply_abs_up(&sum.map(|s| nonneg_sum_up(s, *count)), &suffix[c]));
    }
    product_core::<A, B, O, Op>(p, &qs, Some(&cut), folded)
}

fn product_full<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>>(p: &Pz<A>, q: &Pz<B>) -> Pz<O> {
    product_core::<A, B, O, Op>(p, q, None, [0.0; O])
}

/// The product over all pairs `(i, j)` with `j < cut[i]` (all pairs if `cut`
/// is `None`); `skipped` bounds the magnitudes of the pairs left out.
fn product_core<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>>(p: &Pz<A>, q: &Pz<B>, cut: Option<&[usize]>, skipped: [f64; O]) -> Pz<O> {
    let vars = union_vars(&p.vars, &q.vars);
    let w = words_for(vars.len());
    let rp = remap_rows(&p.rows, &p.vars, &vars);
    let rq = remap_rows(&q.rows, &q.vars, &vars);
    let (np, nq) = (p.len(), q.len());

    let mut folded = skipped;
    let center = Op::apply(&p.center, &q.center);
    let (rows, coeffs) = if np == 0 || nq == 0 {
        // One side is a constant (a point with a remainder): every output
        // monomial is one monomial of the other side times this centre, the
        // rows are already distinct and nothing merges, so no hash table.
        if nq == 0 {
            (rp.into_owned(), p.coeffs.iter().map(|g| Op::apply(g, &q.center)).collect())
        } else {
            (rq.into_owned(), q.coeffs.iter().map(|h| Op::apply(&p.center, h)).collect())
        }
    } else {
        let pairs: usize = match cut {
            Some(c) => c.iter().sum(),
            None => np * nq,
        };
        let mut acc = MonoAcc::<O>::new(w, pairs + np + nq);
        // Centre × monomials, monomials × centre.
        for j in 0..nq {
            acc.add(&rq[j * w..(j + 1) * w], Op::apply(&p.center, &q.coeffs[j]));
        }
        for i in 0..np {
            acc.add(&rp[i * w..(i + 1) * w], Op::apply(&p.coeffs[i], &q.center));
        }
        // Monomials × monomials: fixed-size keys up to 8 words, the general
        // loop beyond.
        match w {
            1 => pairs_fixed::<A, B, O, Op, 1>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            2 => pairs_fixed::<A, B, O, Op, 2>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            3 => pairs_fixed::<A, B, O, Op, 3>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            4 => pairs_fixed::<A, B, O, Op, 4>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            5 => pairs_fixed::<A, B, O, Op, 5>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            6 => pairs_fixed::<A, B, O, Op, 6>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            7 => pairs_fixed::<A, B, O, Op, 7>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            8 => pairs_fixed::<A, B, O, Op, 8>(p, q, &rp, &rq, cut, &mut acc, &mut folded),
            _ => {
                let mut key = vec![0u64; w];
                for i in 0..np {
                    let ri = &rp[i * w..(i + 1) * w];
                    for j in 0..cut.map_or(nq, |c| c[i]) {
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
        }
        {
            let (rows, coeffs, _) = acc.into_parts();
            (rows, coeffs)
        }
    };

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
    let error = DotError::new(depth, products);
    let rem: [f64; O] = std::array::from_fn(|k| {
        let set = add_up(add_up(rr[k], ar[k]), ra[k]);
        add_up(add_up(set, folded[k]), error.of(mags[k]))
    });
    Pz::from_parts(vars, center, rows, coeffs, rem).prune()
}

/// The monomial × monomial pairs for rows of exactly `W` words: the general
/// loop of [`product_core`] with fixed-size keys (same pairs, same order).
#[allow(clippy::too_many_arguments)]
#[inline]
fn pairs_fixed<const A: usize, const B: usize, const O: usize, Op: Bilinear<A, B, O>, const W: usize>(
    p: &Pz<A>,
    q: &Pz<B>,
    rp: &[u64],
    rq: &[u64],
    cut: Option<&[usize]>,
    acc: &mut MonoAcc<O>,
    folded: &mut [f64; O],
) {
    for i in 0..p.len() {
        let ri: &[u64; W] = rp[i * W..(i + 1) * W].try_into().expect("W words");
        for j in 0..cut.map_or(q.len(), |c| c[i]) {
            let rj: &[u64; W] = rq[j * W..(j + 1) * W].try_into().expect("W words");
            let key: [u64; W] = std::array::from_fn(|t| ri[t] + rj[t]);
            if overflowed(&key) {
                *folded = add_up_n(folded, &Op::apply_abs_up(&abs(&p.coeffs[i]), &abs(&q.coeffs[j])));
            } else {
                acc.add_fixed(&key, Op::apply(&p.coeffs[i], &q.coeffs[j]));
            }
        }
    }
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
