//! The float algebra and plain 3-vector / 3×3 helpers.

use super::Algebra;
use crate::interval::{IMat3, IVec3, Interval};

pub type Vec3 = [f64; 3];
/// Row-major 3×3.
pub type Mat3 = [[f64; 3]; 3];
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub fn mat_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

pub fn mat_t_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

pub fn mat_t(a: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// The cross-product matrix `v^×` (`v^× w = v × w`).
pub fn skew(v: Vec3) -> Mat3 {
    let [x, y, z] = v;
    [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]
}

pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// URDF roll-pitch-yaw: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rpy_to_matrix(rpy: Vec3) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Rodrigues' rotation `I + s K + (1 − c) K²` with `K = axis^×`.
pub fn rot_axis_angle(axis: Vec3, s: f64, c: f64) -> Mat3 {
    let k = skew(axis);
    let k2 = mat_mul(&k, &k);
    std::array::from_fn(|i| std::array::from_fn(|j| IDENTITY[i][j] + k2[i][j] + s * k[i][j] - c * k2[i][j]))
}

/// Plain floating-point arithmetic (simulation, control). Not a bound.
#[derive(Clone, Copy, Debug, Default)]
pub struct Float;

impl Algebra for Float {
    type S = f64;
    type V = Vec3;
    type M = Mat3;

    fn s_const(&self, x: f64) -> f64 {
        x
    }
    fn s_add(&self, a: &f64, b: &f64) -> f64 {
        a + b
    }
    fn s_mul(&self, a: &f64, b: &f64) -> f64 {
        a * b
    }
    fn s_scale(&self, a: &f64, k: f64) -> f64 {
        a * k
    }
    fn v_const(&self, v: Vec3) -> Vec3 {
        v
    }
    fn v_add(&self, a: &Vec3, b: &Vec3) -> Vec3 {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
    fn v_sub(&self, a: &Vec3, b: &Vec3) -> Vec3 {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    fn cross(&self, a: &Vec3, b: &Vec3) -> Vec3 {
        cross(a, b)
    }
    fn dot(&self, a: &Vec3, b: &Vec3) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn v_scale(&self, s: &f64, v: &Vec3) -> Vec3 {
        v.map(|x| s * x)
    }
    fn s_times_const_v(&self, s: &f64, v: Vec3) -> Vec3 {
        v.map(|x| s * x)
    }
    fn v_dot_const(&self, v: &Vec3, a: Vec3) -> f64 {
        v[0] * a[0] + v[1] * a[1] + v[2] * a[2]
    }
    fn m_vec(&self, m: &Mat3, v: &Vec3) -> Vec3 {
        mat_vec(m, v)
    }
    fn mt_vec(&self, m: &Mat3, v: &Vec3) -> Vec3 {
        mat_t_vec(m, v)
    }
    fn const_m_vec(&self, c: &Mat3, v: &Vec3) -> Vec3 {
        mat_vec(c, v)
    }
    fn const_mt_vec(&self, c: &Mat3, v: &Vec3) -> Vec3 {
        mat_t_vec(c, v)
    }
    fn rotation(&self, axis: Vec3, q: &f64, _joint: usize) -> Mat3 {
        let (s, c) = q.sin_cos();
        rot_axis_angle(axis, s, c)
    }
    fn s_param(&self, x: Interval) -> f64 {
        x.mid()
    }
    fn v_param(&self, v: &IVec3) -> Vec3 {
        v.0.map(|x| x.mid())
    }
    fn m_param(&self, m: &IMat3) -> Mat3 {
        m.0.map(|r| r.map(|x| x.mid()))
    }
}
