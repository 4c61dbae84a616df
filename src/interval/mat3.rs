//! Interval 3×3 matrices: products with matrices and vectors, transpose.

use super::{IVec3, Interval};
use std::ops::{Add, Mul, Sub};

/// Row-major: `self.0[row][col]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct IMat3(pub [[Interval; 3]; 3]);

impl IMat3 {
    pub const ZERO: IMat3 = IMat3([[Interval::ZERO; 3]; 3]);
    pub const IDENTITY: IMat3 = IMat3([
        [Interval::ONE, Interval::ZERO, Interval::ZERO],
        [Interval::ZERO, Interval::ONE, Interval::ZERO],
        [Interval::ZERO, Interval::ZERO, Interval::ONE],
    ]);

    /// # Panics
    /// If an entry is not finite.
    #[track_caller]
    pub fn from_f64(m: [[f64; 3]; 3]) -> Self {
        IMat3(m.map(|row| row.map(Interval::point)))
    }

    pub fn transpose(self) -> IMat3 {
        IMat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[j][i])))
    }

    // The products below spell out their three rows: an array `map` over
    // closures this large is not inlined, and the call per entry showed in
    // the simulator's profile. The arithmetic is the same, in the same order.

    pub fn mul_vec(self, v: IVec3) -> IVec3 {
        let m = &self.0;
        let row = |i: usize| m[i][0] * v.0[0] + m[i][1] * v.0[1] + m[i][2] * v.0[2];
        IVec3([row(0), row(1), row(2)])
    }

    /// `selfᵀ v`, without forming the transpose (the same sums as
    /// `self.transpose().mul_vec(v)`).
    pub fn t_mul_vec(self, v: IVec3) -> IVec3 {
        let m = &self.0;
        let col = |i: usize| m[0][i] * v.0[0] + m[1][i] * v.0[1] + m[2][i] * v.0[2];
        IVec3([col(0), col(1), col(2)])
    }

    pub fn mul_mat(self, o: IMat3) -> IMat3 {
        let (a, b) = (&self.0, &o.0);
        let e = |i: usize, j: usize| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        IMat3([[e(0, 0), e(0, 1), e(0, 2)], [e(1, 0), e(1, 1), e(1, 2)], [e(2, 0), e(2, 1), e(2, 2)]])
    }

    /// The skew matrix `a^×` with `a^× b = a × b`.
    pub fn skew(a: IVec3) -> IMat3 {
        let [x, y, z] = a.0;
        let o = Interval::ZERO;
        IMat3([[o, -z, y], [z, o, -x], [-y, x, o]])
    }

    pub fn contains(self, m: [[f64; 3]; 3]) -> bool {
        (0..3).all(|i| (0..3).all(|j| self.0[i][j].contains(m[i][j])))
    }
}

impl Add for IMat3 {
    type Output = IMat3;
    fn add(self, o: IMat3) -> IMat3 {
        let (a, b) = (&self.0, &o.0);
        IMat3(std::array::from_fn(|i| [a[i][0] + b[i][0], a[i][1] + b[i][1], a[i][2] + b[i][2]]))
    }
}

impl Sub for IMat3 {
    type Output = IMat3;
    fn sub(self, o: IMat3) -> IMat3 {
        let (a, b) = (&self.0, &o.0);
        IMat3(std::array::from_fn(|i| [a[i][0] - b[i][0], a[i][1] - b[i][1], a[i][2] - b[i][2]]))
    }
}

impl Mul for IMat3 {
    type Output = IMat3;
    fn mul(self, o: IMat3) -> IMat3 {
        self.mul_mat(o)
    }
}

impl Mul<IVec3> for IMat3 {
    type Output = IVec3;
    fn mul(self, v: IVec3) -> IVec3 {
        self.mul_vec(v)
    }
}
