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

    pub fn mul_vec(self, v: IVec3) -> IVec3 {
        IVec3([0, 1, 2].map(|i| {
            self.0[i][0] * v.0[0] + self.0[i][1] * v.0[1] + self.0[i][2] * v.0[2]
        }))
    }

    pub fn mul_mat(self, o: IMat3) -> IMat3 {
        IMat3([0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| self.0[i][0] * o.0[0][j] + self.0[i][1] * o.0[1][j] + self.0[i][2] * o.0[2][j])
        }))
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
        IMat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i][j] + o.0[i][j])))
    }
}

impl Sub for IMat3 {
    type Output = IMat3;
    fn sub(self, o: IMat3) -> IMat3 {
        IMat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i][j] - o.0[i][j])))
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
