//! Interval 3-vectors: sums, scaling, dot and cross products.

use super::Interval;
use std::ops::{Add, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct IVec3(pub [Interval; 3]);

impl IVec3 {
    pub const ZERO: IVec3 = IVec3([Interval::ZERO; 3]);

    /// # Panics
    /// If a component is not finite.
    #[track_caller]
    pub fn from_f64(v: [f64; 3]) -> Self {
        IVec3(v.map(Interval::point))
    }

    pub fn dot(self, o: IVec3) -> Interval {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }

    pub fn cross(self, o: IVec3) -> IVec3 {
        let (a, b) = (self.0, o.0);
        IVec3([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    }

    pub fn scale(self, s: Interval) -> IVec3 {
        let a = &self.0;
        IVec3([a[0] * s, a[1] * s, a[2] * s])
    }

    pub fn hull(self, o: IVec3) -> IVec3 {
        IVec3([0, 1, 2].map(|i| self.0[i].hull(o.0[i])))
    }

    pub fn contains(self, p: [f64; 3]) -> bool {
        (0..3).all(|i| self.0[i].contains(p[i]))
    }
}

impl Add for IVec3 {
    type Output = IVec3;
    fn add(self, o: IVec3) -> IVec3 {
        let (a, b) = (&self.0, &o.0);
        IVec3([a[0] + b[0], a[1] + b[1], a[2] + b[2]])
    }
}

impl Sub for IVec3 {
    type Output = IVec3;
    fn sub(self, o: IVec3) -> IVec3 {
        let (a, b) = (&self.0, &o.0);
        IVec3([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
    }
}

impl Neg for IVec3 {
    type Output = IVec3;
    fn neg(self) -> IVec3 {
        IVec3(self.0.map(|x| -x))
    }
}
