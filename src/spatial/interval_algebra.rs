//! The interval algebra: every result encloses the float formula's exact
//! value over all members of the inputs.

use super::{Algebra, Mat3, Vec3};
use crate::interval::{IMat3, IVec3, Interval};

#[derive(Clone, Copy, Debug, Default)]
pub struct Intervals;

fn iv(x: f64) -> Interval {
    Interval::point(x)
}

/// `c · v` for a constant row `c`: `Σ_k [c_k, c_k] · v_k` in the order of
/// `IMat3::mul_vec`, each product by [`Interval::scale`] (the same ends).
#[inline]
fn const_row_times(c: Vec3, v: &IVec3) -> Interval {
    v.0[0].scale(c[0]) + v.0[1].scale(c[1]) + v.0[2].scale(c[2])
}

/// `K = axis^×` (floats), `K²` and `I + K²` (intervals) of a joint axis,
/// formed once per axis and thread: every joint's rotation needs them, and a
/// serial arm's axes repeat (all of the built-in arm's are `z`). A cache hit
/// returns what the computation gave for the same axis bits.
fn axis_matrices(axis: Vec3) -> (Mat3, IMat3, IMat3) {
    type Entry = Option<([u64; 3], Mat3, IMat3, IMat3)>;
    thread_local! {
        static LAST: std::cell::Cell<Entry> = const { std::cell::Cell::new(None) };
    }
    let key = axis.map(f64::to_bits);
    LAST.with(|last| {
        if let Some((k, kf, k2, base)) = last.get() {
            if k == key {
                return (kf, k2, base);
            }
        }
        let kf = super::float::skew(axis);
        // K² scales by K's floats: the same ends as the products with its
        // point intervals.
        let k2 = IMat3(std::array::from_fn(|i| std::array::from_fn(|j| iv(kf[i][0]).scale(kf[0][j]) + iv(kf[i][1]).scale(kf[1][j]) + iv(kf[i][2]).scale(kf[2][j]))));
        let base = IMat3::IDENTITY + k2;
        last.set(Some((key, kf, k2, base)));
        (kf, k2, base)
    })
}

const Z_AXIS: Vec3 = [0.0, 0.0, 1.0];

/// Whether `m` has the pattern of a rotation about `z` (`[2][2]` exactly 1,
/// the rest of the last row and column exactly 0), so that its products with
/// a vector may skip those exact terms. Any matrix with that pattern may:
/// the skipped products are exact.
#[inline]
fn is_z_rotation(m: &IMat3) -> bool {
    let m = &m.0;
    let zero = |x: Interval| x.lo() == 0.0 && x.hi() == 0.0;
    m[2][2].lo() == 1.0 && m[2][2].hi() == 1.0 && zero(m[0][2]) && zero(m[1][2]) && zero(m[2][0]) && zero(m[2][1])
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
        a.scale(k)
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
        IVec3([s.scale(v[0]), s.scale(v[1]), s.scale(v[2])])
    }
    fn v_dot_const(&self, v: &IVec3, a: Vec3) -> Interval {
        v.0[0].scale(a[0]) + v.0[1].scale(a[1]) + v.0[2].scale(a[2])
    }
    fn m_vec(&self, m: &IMat3, v: &IVec3) -> IVec3 {
        if is_z_rotation(m) {
            let (m, v) = (&m.0, &v.0);
            return IVec3([m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1], v[2]]);
        }
        m.mul_vec(*v)
    }
    fn mt_vec(&self, m: &IMat3, v: &IVec3) -> IVec3 {
        if is_z_rotation(m) {
            let (m, v) = (&m.0, &v.0);
            return IVec3([m[0][0] * v[0] + m[1][0] * v[1], m[0][1] * v[0] + m[1][1] * v[1], v[2]]);
        }
        m.t_mul_vec(*v)
    }
    fn const_m_vec(&self, c: &Mat3, v: &IVec3) -> IVec3 {
        IVec3([const_row_times(c[0], v), const_row_times(c[1], v), const_row_times(c[2], v)])
    }
    fn const_mt_vec(&self, c: &Mat3, v: &IVec3) -> IVec3 {
        let col = |i: usize| const_row_times([c[0][i], c[1][i], c[2][i]], v);
        IVec3([col(0), col(1), col(2)])
    }
    fn rotation(&self, axis: Vec3, q: &Interval, _joint: usize) -> IMat3 {
        let (s, c) = q.sin_cos();
        if axis.map(f64::to_bits) == Z_AXIS.map(f64::to_bits) {
            // Rodrigues' formula about z, term by term: the zeros and the one
            // are exact, so no arithmetic (and no widening) is needed.
            let (o, l) = (Interval::ZERO, Interval::ONE);
            return IMat3([[c, -s, o], [s, c, o], [o, o, l]]);
        }
        // Rodrigues with K = axis^× (a point matrix); s·K scales by K's floats.
        let (kf, k2, base) = axis_matrices(axis);
        IMat3(std::array::from_fn(|i| std::array::from_fn(|j| base.0[i][j] + s.scale(kf[i][j]) - c * k2.0[i][j])))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The constant operations by `Interval::scale` give the same ends, bit
    /// for bit, as the general interval products with point intervals they
    /// replace (random signs, zeros of both signs, thin and wide intervals).
    #[test]
    fn constant_operations_equal_the_products_with_point_intervals() {
        let mut next = crate::test_rng::xorshift64(0x9E37_79B9_7F4A_7C15);
        let mut float = move || {
            let r = next();
            match r % 7 {
                0 => 0.0,
                1 => -0.0,
                2 => 1.0,
                _ => ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((r % 5) as i32 - 2),
            }
        };
        let same = |a: Interval, b: Interval| a.lo().to_bits() == b.lo().to_bits() && a.hi().to_bits() == b.hi().to_bits();
        let alg = Intervals;
        let (mut checked, mut z_axes) = (0, 0);
        for _ in 0..20_000 {
            let mut interval = || {
                let (x, y) = (float(), float());
                Interval::new(x.min(y), x.max(y)).unwrap()
            };
            let v = IVec3([interval(), interval(), interval()]);
            let s = interval();
            let c: Mat3 = std::array::from_fn(|_| std::array::from_fn(|_| float()));
            let a: Vec3 = std::array::from_fn(|_| float());
            let m = IMat3::from_f64(c);
            for i in 0..3 {
                assert!(same(alg.const_m_vec(&c, &v).0[i], m.mul_vec(v).0[i]));
                assert!(same(alg.const_mt_vec(&c, &v).0[i], m.transpose().mul_vec(v).0[i]));
                assert!(same(alg.s_times_const_v(&s, a).0[i], s * Interval::point(a[i])));
                assert!(same(v.0[i].scale(a[i]), Interval::point(a[i]) * v.0[i]));
                let b = float();
                assert!(same(Interval::product_of_points(a[i], b), Interval::point(a[i]) * Interval::point(b)));
            }
            assert!(same(alg.v_dot_const(&v, a), v.dot(IVec3::from_f64(a))));
            assert!(same(alg.s_scale(&s, a[0]), s * Interval::point(a[0])));
            // Rodrigues as before: K and K² as interval products of points.
            let axis = [a[0], a[1], a[2]];
            let k = IMat3::skew(IVec3::from_f64(axis));
            let k2 = k.mul_mat(k);
            let (sn, cs) = s.sin_cos();
            let mut r = IMat3::IDENTITY + k2;
            for i in 0..3 {
                for j in 0..3 {
                    r.0[i][j] = r.0[i][j] + sn * k.0[i][j] - cs * k2.0[i][j];
                }
            }
            let got = alg.rotation(axis, &s, 0);
            if axis.map(f64::to_bits) == Z_AXIS.map(f64::to_bits) {
                // About z, term by term: inside the general formula's enclosure.
                assert!((0..9).all(|e| r.0[e / 3][e % 3].contains_interval(got.0[e / 3][e % 3])), "{got:?} vs {r:?}");
                z_axes += 1;
            } else {
                assert!((0..9).all(|e| same(got.0[e / 3][e % 3], r.0[e / 3][e % 3])));
            }
            // The products with a z rotation skip only exact terms: inside
            // the general products' enclosures.
            let z = alg.rotation(Z_AXIS, &s, 0);
            for (fast, general) in [(alg.m_vec(&z, &v), z.mul_vec(v)), (alg.mt_vec(&z, &v), z.t_mul_vec(v))] {
                assert!((0..3).all(|i| general.0[i].contains_interval(fast.0[i])), "{fast:?} vs {general:?}");
            }
            assert!(is_z_rotation(&z));
            checked += 1;
        }
        assert_eq!(checked, 20_000);
        assert!(z_axes > 0, "no sample drew the z axis");
        // One entry off the pattern, and the general products are used.
        let mut near = alg.rotation(Z_AXIS, &Interval::point(0.3), 0);
        near.0[2][0] = Interval::point(1e-300);
        assert!(!is_z_rotation(&near));
    }
}
