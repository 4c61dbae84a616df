//! Layer 3: small 3-vector / 3×3-matrix helpers on floats, and the
//! [`Algebra`] trait that floats, intervals, interval duals (value and
//! partial-derivative enclosures) and polynomial zonotopes implement, so that
//! every dynamics algorithm is written once.

mod float;
mod interval_algebra;
pub mod interval_dual;
mod pz_algebra;

pub use float::{cross, mat_mul, mat_t, mat_vec, mat_t_vec, rot_axis_angle, rpy_to_matrix, skew, Float, Mat3, Vec3, IDENTITY};
pub use interval_algebra::Intervals;
pub use interval_dual::{IDual, IntervalDuals};
pub use pz_algebra::Pzs;

use crate::interval::{IMat3, IVec3, Interval};

/// Arithmetic on scalars `S`, 3-vectors `V` and 3×3 matrices `M` of one
/// number type. Methods take `&self` so an algebra can carry settings (the
/// Taylor options of PZ enclosures).
pub trait Algebra {
    type S: Clone + std::fmt::Debug;
    type V: Clone + std::fmt::Debug;
    type M: Clone + std::fmt::Debug;

    fn s_const(&self, x: f64) -> Self::S;
    fn s_add(&self, a: &Self::S, b: &Self::S) -> Self::S;
    fn s_mul(&self, a: &Self::S, b: &Self::S) -> Self::S;
    fn s_scale(&self, a: &Self::S, k: f64) -> Self::S;

    fn v_const(&self, v: Vec3) -> Self::V;
    fn v_add(&self, a: &Self::V, b: &Self::V) -> Self::V;
    fn v_sub(&self, a: &Self::V, b: &Self::V) -> Self::V;
    fn cross(&self, a: &Self::V, b: &Self::V) -> Self::V;
    fn dot(&self, a: &Self::V, b: &Self::V) -> Self::S;
    /// `s · v`.
    fn v_scale(&self, s: &Self::S, v: &Self::V) -> Self::V;
    /// `v · k` for a constant vector `v` (e.g. `q̇_j z_j`).
    fn s_times_const_v(&self, s: &Self::S, v: Vec3) -> Self::V;
    /// `v · a` for a constant `a` (component of a constant vector).
    fn v_dot_const(&self, v: &Self::V, a: Vec3) -> Self::S;

    fn m_vec(&self, m: &Self::M, v: &Self::V) -> Self::V;
    fn mt_vec(&self, m: &Self::M, v: &Self::V) -> Self::V;
    /// `C · v` and `Cᵀ · v` for a constant float matrix `C` (joint origins).
    fn const_m_vec(&self, c: &Mat3, v: &Self::V) -> Self::V;
    fn const_mt_vec(&self, c: &Mat3, v: &Self::V) -> Self::V;

    /// Rotation about the unit axis `axis` by the angle `q` (Rodrigues:
    /// `I + sin q K + (1 − cos q) K²`; the same formula for every algebra).
    /// `joint` identifies the joint (for indeterminates of enclosures).
    fn rotation(&self, axis: Vec3, q: &Self::S, joint: usize) -> Self::M;

    /// Parameters: a scalar, vector or matrix from interval data (a point
    /// algebra takes the midpoint; set algebras enclose the interval).
    fn s_param(&self, x: Interval) -> Self::S;
    fn v_param(&self, v: &IVec3) -> Self::V;
    fn m_param(&self, m: &IMat3) -> Self::M;
}

/// Matrix arithmetic needed by composite-body algorithms (CRBA).
pub trait MatAlgebra: Algebra {
    fn m_const(&self, m: Mat3) -> Self::M;
    fn m_add(&self, a: &Self::M, b: &Self::M) -> Self::M;
    fn m_sub(&self, a: &Self::M, b: &Self::M) -> Self::M;
    fn m_mul(&self, a: &Self::M, b: &Self::M) -> Self::M;
    fn m_t(&self, a: &Self::M) -> Self::M;
    fn m_scale(&self, s: &Self::S, a: &Self::M) -> Self::M;
    /// `v^×`, the matrix with `v^× w = v × w`.
    fn skew(&self, v: &Self::V) -> Self::M;
}

impl MatAlgebra for Float {
    fn m_const(&self, m: Mat3) -> Mat3 {
        m
    }
    fn m_add(&self, a: &Mat3, b: &Mat3) -> Mat3 {
        std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
    }
    fn m_sub(&self, a: &Mat3, b: &Mat3) -> Mat3 {
        std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] - b[i][j]))
    }
    fn m_mul(&self, a: &Mat3, b: &Mat3) -> Mat3 {
        mat_mul(a, b)
    }
    fn m_t(&self, a: &Mat3) -> Mat3 {
        mat_t(a)
    }
    fn m_scale(&self, s: &f64, a: &Mat3) -> Mat3 {
        a.map(|r| r.map(|x| s * x))
    }
    fn skew(&self, v: &Vec3) -> Mat3 {
        float::skew(*v)
    }
}

impl MatAlgebra for Intervals {
    fn m_const(&self, m: Mat3) -> IMat3 {
        IMat3::from_f64(m)
    }
    fn m_add(&self, a: &IMat3, b: &IMat3) -> IMat3 {
        *a + *b
    }
    fn m_sub(&self, a: &IMat3, b: &IMat3) -> IMat3 {
        *a - *b
    }
    fn m_mul(&self, a: &IMat3, b: &IMat3) -> IMat3 {
        a.mul_mat(*b)
    }
    fn m_t(&self, a: &IMat3) -> IMat3 {
        a.transpose()
    }
    fn m_scale(&self, s: &Interval, a: &IMat3) -> IMat3 {
        IMat3(a.0.map(|r| r.map(|x| *s * x)))
    }
    fn skew(&self, v: &IVec3) -> IMat3 {
        IMat3::skew(*v)
    }
}
