//! Forward-mode automatic differentiation over intervals: every scalar is a
//! value enclosure together with enclosures of its partial derivatives with
//! respect to a few chosen variables (at most [`MAX_VARS`]).
//!
//! Seed a variable `x_i` ranging over a box `X_i` with [`IDual::var`]; run an
//! algorithm written over [`Algebra`] (the RNEA) with [`IntervalDuals`]; then
//! for every output `g`, `value()` encloses `{g(x) : x ∈ X}` (the same as the
//! [`Intervals`](super::Intervals) algebra computes) and `partial(i)`
//! encloses `{∂g/∂x_i (x) : x ∈ X}`. Parameters (`s_param`, …) and
//! constants carry no derivative: they are interval constants, so the
//! enclosures hold for every parameter in their boxes.
//!
//! Soundness: each operation applies the differentiation rule of the exact
//! operation (sum, product, `sin`, `cos`) to the operands' enclosures in
//! outward-rounded interval arithmetic; by inclusion isotonicity the result
//! contains the exact value and derivative at every point of the box.
//! Proof: `proofs/certificate_verifier.md` (mean-value form).
//!
//! Only `interval` is used here: no polynomial zonotopes.

use super::{Algebra, Mat3, Vec3};
use crate::interval::{IMat3, IVec3, Interval};

/// Most derivative components one scalar carries (three per joint of a
/// seven-joint arm is 21).
pub const MAX_VARS: usize = 24;

/// An interval value and interval partial derivatives.
///
/// Invariant: `d[i]` is the zero interval for `i ≥ n` (those partials are
/// exactly zero), so operations only touch the first `n` components.
#[derive(Clone, Copy, Debug)]
pub struct IDual {
    v: Interval,
    d: [Interval; MAX_VARS],
    n: usize,
}

impl IDual {
    /// A quantity that does not depend on the variables.
    pub fn constant(v: Interval) -> Self {
        IDual { v, d: [Interval::ZERO; MAX_VARS], n: 0 }
    }

    /// The variable `x_index` ranging over `range` (`∂x_i/∂x_i = 1`).
    ///
    /// # Panics
    /// If `index ≥ MAX_VARS`.
    #[track_caller]
    pub fn var(range: Interval, index: usize) -> Self {
        assert!(index < MAX_VARS, "IDual::var: index {index} ≥ MAX_VARS = {MAX_VARS}");
        let mut d = [Interval::ZERO; MAX_VARS];
        d[index] = Interval::ONE;
        IDual { v: range, d, n: index + 1 }
    }

    /// Enclosure of the value over the box.
    pub fn value(&self) -> Interval {
        self.v
    }

    /// Enclosure of `∂/∂x_i` over the box (exactly zero beyond the seeded ones).
    pub fn partial(&self, i: usize) -> Interval {
        if i < self.n {
            self.d[i]
        } else {
            Interval::ZERO
        }
    }

    /// Number of leading partials that may be non-zero.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    pub fn add(&self, o: &IDual) -> IDual {
        let n = self.n.max(o.n);
        let mut d = [Interval::ZERO; MAX_VARS];
        for (i, x) in d.iter_mut().enumerate().take(n) {
            *x = match (i < self.n, i < o.n) {
                (true, true) => self.d[i] + o.d[i],
                (true, false) => self.d[i],
                _ => o.d[i],
            };
        }
        IDual { v: self.v + o.v, d, n }
    }

    pub fn neg(&self) -> IDual {
        let mut r = *self;
        r.v = -r.v;
        for x in r.d.iter_mut().take(r.n) {
            *x = -*x;
        }
        r
    }

    pub fn sub(&self, o: &IDual) -> IDual {
        self.add(&o.neg())
    }

    /// Product rule: `(ab)' = a' b + a b'`, each factor's value enclosing it
    /// over the box.
    pub fn mul(&self, o: &IDual) -> IDual {
        // An exact constant zero factor: the product and its derivatives
        // are exactly zero.
        if (self.n == 0 && self.v == Interval::ZERO) || (o.n == 0 && o.v == Interval::ZERO) {
            return IDual::constant(Interval::ZERO);
        }
        let n = self.n.max(o.n);
        let mut d = [Interval::ZERO; MAX_VARS];
        for (i, x) in d.iter_mut().enumerate().take(n) {
            *x = match (i < self.n, i < o.n) {
                (true, true) => self.d[i] * o.v + self.v * o.d[i],
                (true, false) => self.d[i] * o.v,
                _ => self.v * o.d[i],
            };
        }
        IDual { v: self.v * o.v, d, n }
    }

    /// `c · self` for an interval constant `c`.
    pub fn scale(&self, c: Interval) -> IDual {
        let mut r = *self;
        r.v = c * r.v;
        for x in r.d.iter_mut().take(r.n) {
            *x = c * *x;
        }
        r
    }

    /// `self²` (value: the exact range of a square; derivative `2 x x'`).
    pub fn sqr(&self) -> IDual {
        let two_v = Interval::point(2.0) * self.v;
        let mut r = *self;
        r.v = self.v.sqr();
        for x in r.d.iter_mut().take(r.n) {
            *x = two_v * *x;
        }
        r
    }

    /// `sin` and `cos` together: `sin' = cos · x'`, `cos' = −sin · x'`.
    pub fn sin_cos(&self) -> (IDual, IDual) {
        let (s, c) = self.v.sin_cos();
        let (mut ds, mut dc) = (*self, *self);
        ds.v = s;
        dc.v = c;
        for i in 0..self.n {
            ds.d[i] = c * self.d[i];
            dc.d[i] = -(s * self.d[i]);
        }
        (ds, dc)
    }
}

fn cst(x: f64) -> IDual {
    IDual::constant(Interval::point(x))
}

/// `Σ_k c_k v_k` for float constants `c_k` (an exact zero coefficient
/// contributes exactly nothing and is skipped).
fn const_combo(c: [f64; 3], v: &[IDual; 3]) -> IDual {
    let mut acc: Option<IDual> = None;
    for k in 0..3 {
        if c[k] != 0.0 {
            let t = v[k].scale(Interval::point(c[k]));
            acc = Some(match acc {
                Some(a) => a.add(&t),
                None => t,
            });
        }
    }
    acc.unwrap_or_else(|| cst(0.0))
}

fn dot3(a: &[IDual; 3], b: &[IDual; 3]) -> IDual {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}

/// The interval forward-mode dual algebra: scalars [`IDual`], vectors
/// `[IDual; 3]`, row-major matrices `[[IDual; 3]; 3]`.
#[derive(Clone, Copy, Debug, Default)]
pub struct IntervalDuals;

pub type DVec3 = [IDual; 3];
pub type DMat3 = [[IDual; 3]; 3];

impl IntervalDuals {
    /// The value enclosures of a vector.
    pub fn values(v: &DVec3) -> IVec3 {
        IVec3(v.each_ref().map(|x| x.value()))
    }
}

impl Algebra for IntervalDuals {
    type S = IDual;
    type V = DVec3;
    type M = DMat3;

    fn s_const(&self, x: f64) -> IDual {
        cst(x)
    }
    fn s_add(&self, a: &IDual, b: &IDual) -> IDual {
        a.add(b)
    }
    fn s_mul(&self, a: &IDual, b: &IDual) -> IDual {
        a.mul(b)
    }
    fn s_scale(&self, a: &IDual, k: f64) -> IDual {
        a.scale(Interval::point(k))
    }
    fn v_const(&self, v: Vec3) -> DVec3 {
        v.map(cst)
    }
    fn v_add(&self, a: &DVec3, b: &DVec3) -> DVec3 {
        std::array::from_fn(|i| a[i].add(&b[i]))
    }
    fn v_sub(&self, a: &DVec3, b: &DVec3) -> DVec3 {
        std::array::from_fn(|i| a[i].sub(&b[i]))
    }
    fn cross(&self, a: &DVec3, b: &DVec3) -> DVec3 {
        [
            a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
            a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
            a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
        ]
    }
    fn dot(&self, a: &DVec3, b: &DVec3) -> IDual {
        dot3(a, b)
    }
    fn v_scale(&self, s: &IDual, v: &DVec3) -> DVec3 {
        std::array::from_fn(|i| v[i].mul(s))
    }
    fn s_times_const_v(&self, s: &IDual, v: Vec3) -> DVec3 {
        v.map(|x| s.scale(Interval::point(x)))
    }
    fn v_dot_const(&self, v: &DVec3, a: Vec3) -> IDual {
        const_combo(a, v)
    }
    fn m_vec(&self, m: &DMat3, v: &DVec3) -> DVec3 {
        std::array::from_fn(|i| dot3(&m[i], v))
    }
    fn mt_vec(&self, m: &DMat3, v: &DVec3) -> DVec3 {
        std::array::from_fn(|i| dot3(&[m[0][i], m[1][i], m[2][i]], v))
    }
    fn const_m_vec(&self, c: &Mat3, v: &DVec3) -> DVec3 {
        std::array::from_fn(|i| const_combo(c[i], v))
    }
    fn const_mt_vec(&self, c: &Mat3, v: &DVec3) -> DVec3 {
        std::array::from_fn(|i| const_combo([c[0][i], c[1][i], c[2][i]], v))
    }
    /// Rodrigues, `R = (I + K²) + sin q · K − cos q · K²` entrywise, with the
    /// derivative of each entry `(cos q · K − (−sin q) · K²) q'` from
    /// [`IDual::sin_cos`].
    fn rotation(&self, axis: Vec3, q: &IDual, _joint: usize) -> DMat3 {
        let k = super::float::skew(axis);
        let ki = IMat3::from_f64(k);
        let k2 = ki.mul_mat(ki);
        let base = IMat3::IDENTITY + k2;
        let (s, c) = q.sin_cos();
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let r = IDual::constant(base.0[i][j]);
                let r = if k[i][j] != 0.0 { r.add(&s.scale(ki.0[i][j])) } else { r };
                if k2.0[i][j] != Interval::ZERO {
                    r.sub(&c.scale(k2.0[i][j]))
                } else {
                    r
                }
            })
        })
    }
    fn s_param(&self, x: Interval) -> IDual {
        IDual::constant(x)
    }
    fn v_param(&self, v: &IVec3) -> DVec3 {
        v.0.map(IDual::constant)
    }
    fn m_param(&self, m: &IMat3) -> DMat3 {
        m.0.map(|r| r.map(IDual::constant))
    }
}

#[cfg(test)]
mod tests {
    use super::IDual;
    use crate::interval::Interval;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).unwrap()
    }

    #[test]
    fn interval_dual_rules_contain_exact_values() {
        // f(x, y) = sin(x) · y² − cos(x) + 3 y over X = [0.2, 0.5], Y = [−1, 0.5].
        let (xb, yb) = (iv(0.2, 0.5), iv(-1.0, 0.5));
        let x = IDual::var(xb, 0);
        let y = IDual::var(yb, 1);
        let (s, c) = x.sin_cos();
        let f = s.mul(&y.sqr()).sub(&c).add(&y.scale(Interval::point(3.0)));
        let mut checked = 0;
        for i in 0..=20 {
            for j in 0..=20 {
                let (px, py) = (0.2 + 0.3 * i as f64 / 20.0, -1.0 + 1.5 * j as f64 / 20.0);
                let v = px.sin() * py * py - px.cos() + 3.0 * py;
                let dx = px.cos() * py * py + px.sin();
                let dy = 2.0 * px.sin() * py + 3.0;
                assert!(f.value().contains(v) && f.partial(0).contains(dx) && f.partial(1).contains(dy), "{px} {py}");
                checked += 1;
            }
        }
        assert_eq!(checked, 441);
        assert_eq!(f.partial(5), Interval::ZERO);
        assert_eq!(IDual::constant(xb).len(), 0);
    }
}
