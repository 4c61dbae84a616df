//! The interval algebra: every result encloses the float formula's exact
//! value over all members of the inputs.

use super::{Algebra, Mat3, Vec3};
use crate::interval::{IMat3, IVec3, Interval};

#[derive(Clone, Copy, Debug, Default)]
pub struct Intervals;

fn iv(x: f64) -> Interval {
    Interval::point(x)
}

impl Algebra for Intervals {
    type S = Interval;
    type V = IVec3;
    type M = IMat3;

    fn s_const(&self, x: f64) -> Interval {
        iv(x)
    }
    fn s_add(&self, a: &Interval, b: &Interval) -> Interval {
        *a + *b
    }
    fn s_mul(&self, a: &Interval, b: &Interval) -> Interval {
        *a * *b
    }
    fn s_scale(&self, a: &Interval, k: f64) -> Interval {
        *a * iv(k)
    }
    fn v_const(&self, v: Vec3) -> IVec3 {
        IVec3::from_f64(v)
    }
    fn v_add(&self, a: &IVec3, b: &IVec3) -> IVec3 {
        *a + *b
    }
    fn v_sub(&self, a: &IVec3, b: &IVec3) -> IVec3 {
        *a - *b
    }
    fn cross(&self, a: &IVec3, b: &IVec3) -> IVec3 {
        a.cross(*b)
    }
    fn dot(&self, a: &IVec3, b: &IVec3) -> Interval {
        a.dot(*b)
    }
    fn v_scale(&self, s: &Interval, v: &IVec3) -> IVec3 {
        v.scale(*s)
    }
    fn s_times_const_v(&self, s: &Interval, v: Vec3) -> IVec3 {
        IVec3(v.map(|x| *s * iv(x)))
    }
    fn v_dot_const(&self, v: &IVec3, a: Vec3) -> Interval {
        v.dot(IVec3::from_f64(a))
    }
    fn m_vec(&self, m: &IMat3, v: &IVec3) -> IVec3 {
        m.mul_vec(*v)
    }
    fn mt_vec(&self, m: &IMat3, v: &IVec3) -> IVec3 {
        m.transpose().mul_vec(*v)
    }
    fn const_m_vec(&self, c: &Mat3, v: &IVec3) -> IVec3 {
        IMat3::from_f64(*c).mul_vec(*v)
    }
    fn const_mt_vec(&self, c: &Mat3, v: &IVec3) -> IVec3 {
        IMat3::from_f64(*c).transpose().mul_vec(*v)
    }
    fn rotation(&self, axis: Vec3, q: &Interval, _joint: usize) -> IMat3 {
        let k = IMat3::skew(IVec3::from_f64(axis));
        let k2 = k.mul_mat(k);
        let (s, c) = q.sin_cos();
        let mut r = IMat3::IDENTITY + k2;
        for i in 0..3 {
            for j in 0..3 {
                r.0[i][j] = r.0[i][j] + s * k.0[i][j] - c * k2.0[i][j];
            }
        }
        r
    }
    fn s_param(&self, x: Interval) -> Interval {
        x
    }
    fn v_param(&self, v: &IVec3) -> IVec3 {
        *v
    }
    fn m_param(&self, m: &IMat3) -> IMat3 {
        *m
    }
}
