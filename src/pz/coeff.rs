//! Coefficients are fixed arrays of `N` floats: `N = 1` scalars, `N = 3`
//! 3-vectors, `N = 9` row-major 3×3 matrices. Products between them are
//! [`Bilinear`] maps, each with a round-to-nearest kernel and an upward-rounded
//! kernel on magnitudes that bounds it (`|B(a, b)| ≤ B_abs(|a|, |b|)` entrywise).

use crate::interval::round::{add_up_nonneg, mul_up_nonneg};

#[inline]
pub(crate) fn abs<const N: usize>(a: &[f64; N]) -> [f64; N] {
    a.map(f64::abs)
}

/// `a + b` entrywise, rounded up, for non-negative magnitude bounds (every
/// caller's case; see [`add_up_nonneg`]).
#[inline]
pub(crate) fn add_up_n<const N: usize>(a: &[f64; N], b: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|k| add_up_nonneg(a[k], b[k]))
}

/// Squared Euclidean norm of a coefficient (ordering and thresholds only; not a bound).
#[inline]
pub(crate) fn norm_sq<const N: usize>(a: &[f64; N]) -> f64 {
    a.iter().map(|x| x * x).sum()
}

/// A bilinear map `R^A × R^B → R^O` on coefficients.
pub trait Bilinear<const A: usize, const B: usize, const O: usize> {
    /// Largest number of products summed into one output entry.
    const TERMS: usize;
    /// Round-to-nearest evaluation.
    fn apply(a: &[f64; A], b: &[f64; B]) -> [f64; O];
    /// For `a, b ≥ 0`: an upper bound of the same map with every product
    /// counted positively, i.e. of `|apply|` over all sign patterns.
    fn apply_abs_up(a: &[f64; A], b: &[f64; B]) -> [f64; O];
}

/// Scalar × coefficient of any shape.
pub struct ScalarLeft;
impl<const N: usize> Bilinear<1, N, N> for ScalarLeft {
    const TERMS: usize = 1;
    #[inline]
    fn apply(a: &[f64; 1], b: &[f64; N]) -> [f64; N] {
        b.map(|x| a[0] * x)
    }
    fn apply_abs_up(a: &[f64; 1], b: &[f64; N]) -> [f64; N] {
        b.map(|x| mul_up_nonneg(a[0], x))
    }
}

/// Matrix × vector.
pub struct MatVec;
impl Bilinear<9, 3, 3> for MatVec {
    const TERMS: usize = 3;
    #[inline]
    fn apply(m: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2])
    }
    fn apply_abs_up(m: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| {
            add_up_nonneg(add_up_nonneg(mul_up_nonneg(m[3 * i], v[0]), mul_up_nonneg(m[3 * i + 1], v[1])), mul_up_nonneg(m[3 * i + 2], v[2]))
        })
    }
}

/// Transposed matrix × vector: `out_i = Σ_k m_ki v_k`.
pub struct MatTVec;
impl Bilinear<9, 3, 3> for MatTVec {
    const TERMS: usize = 3;
    #[inline]
    fn apply(m: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| m[i] * v[0] + m[3 + i] * v[1] + m[6 + i] * v[2])
    }
    fn apply_abs_up(m: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| add_up_nonneg(add_up_nonneg(mul_up_nonneg(m[i], v[0]), mul_up_nonneg(m[3 + i], v[1])), mul_up_nonneg(m[6 + i], v[2])))
    }
}

/// Matrix × matrix.
pub struct MatMat;
impl Bilinear<9, 9, 9> for MatMat {
    const TERMS: usize = 3;
    #[inline]
    fn apply(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
        std::array::from_fn(|k| {
            let (i, j) = (k / 3, k % 3);
            a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]
        })
    }
    fn apply_abs_up(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
        std::array::from_fn(|k| {
            let (i, j) = (k / 3, k % 3);
            add_up_nonneg(add_up_nonneg(mul_up_nonneg(a[3 * i], b[j]), mul_up_nonneg(a[3 * i + 1], b[3 + j])), mul_up_nonneg(a[3 * i + 2], b[6 + j]))
        })
    }
}

/// Cross product of 3-vectors.
pub struct Cross;
impl Bilinear<3, 3, 3> for Cross {
    const TERMS: usize = 2;
    #[inline]
    fn apply(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    }
    fn apply_abs_up(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        [
            add_up_nonneg(mul_up_nonneg(a[1], b[2]), mul_up_nonneg(a[2], b[1])),
            add_up_nonneg(mul_up_nonneg(a[2], b[0]), mul_up_nonneg(a[0], b[2])),
            add_up_nonneg(mul_up_nonneg(a[0], b[1]), mul_up_nonneg(a[1], b[0])),
        ]
    }
}

/// Dot product of 3-vectors.
pub struct Dot;
impl Bilinear<3, 3, 1> for Dot {
    const TERMS: usize = 3;
    #[inline]
    fn apply(a: &[f64; 3], b: &[f64; 3]) -> [f64; 1] {
        [a[0] * b[0] + a[1] * b[1] + a[2] * b[2]]
    }
    fn apply_abs_up(a: &[f64; 3], b: &[f64; 3]) -> [f64; 1] {
        [add_up_nonneg(add_up_nonneg(mul_up_nonneg(a[0], b[0]), mul_up_nonneg(a[1], b[1])), mul_up_nonneg(a[2], b[2]))]
    }
}
