//! The polynomial-zonotope algebra: scalars `Pz<1>`, vectors `Pz<3>`,
//! matrices `Pz<9>`, with the Taylor settings for joint rotations.

use super::{Algebra, Mat3, Vec3};
use crate::interval::{IMat3, IVec3, Interval};
use crate::pz::{product_with_cutoff, Cross, Dot, IndetId, IndetKind, IntervalAs, MatTVec, MatVec, Pz, ReduceOptions, RemainderAs, ScalarLeft, TaylorOptions};

#[derive(Clone, Copy, Debug, Default)]
pub struct Pzs {
    pub sin: TaylorOptions,
    pub cos: TaylorOptions,
    /// Applied to the result of every product (keeps set sizes bounded;
    /// `k`-only monomials are folded last).
    pub reduce: Option<ReduceOptions>,
    /// Relative cutoff below which monomial pairs of a product go straight to
    /// the remainder (`product_with_cutoff`); 0 forms every pair.
    pub cutoff: f64,
}

impl Pzs {
    fn r<const N: usize>(&self, p: Pz<N>) -> Pz<N> {
        match &self.reduce {
            Some(o) => p.reduce_into(o),
            None => p,
        }
    }
}

fn flat(c: &Mat3) -> [f64; 9] {
    std::array::from_fn(|k| c[k / 3][k % 3])
}

fn flat_t(c: &Mat3) -> [f64; 9] {
    std::array::from_fn(|k| c[k % 3][k / 3])
}

fn boxed<const N: usize>(ivs: [Interval; N]) -> Pz<N> {
    // Parameter intervals are bounded by construction (validated models).
    Pz::from_intervals(ivs, IntervalAs::Remainder).expect("bounded parameter interval")
}

impl Algebra for Pzs {
    type S = Pz<1>;
    type V = Pz<3>;
    type M = Pz<9>;

    fn s_const(&self, x: f64) -> Pz<1> {
        Pz::scalar(x)
    }
    fn s_add(&self, a: &Pz<1>, b: &Pz<1>) -> Pz<1> {
        a.add(b)
    }
    fn s_mul(&self, a: &Pz<1>, b: &Pz<1>) -> Pz<1> {
        self.r(product_with_cutoff::<1, 1, 1, ScalarLeft>(a, b, self.cutoff))
    }
    fn s_scale(&self, a: &Pz<1>, k: f64) -> Pz<1> {
        a.scale(k)
    }
    fn v_const(&self, v: Vec3) -> Pz<3> {
        Pz::constant(v)
    }
    fn v_add(&self, a: &Pz<3>, b: &Pz<3>) -> Pz<3> {
        a.add(b)
    }
    fn v_sub(&self, a: &Pz<3>, b: &Pz<3>) -> Pz<3> {
        a.sub(b)
    }
    fn cross(&self, a: &Pz<3>, b: &Pz<3>) -> Pz<3> {
        self.r(product_with_cutoff::<3, 3, 3, Cross>(a, b, self.cutoff))
    }
    fn dot(&self, a: &Pz<3>, b: &Pz<3>) -> Pz<1> {
        self.r(product_with_cutoff::<3, 3, 1, Dot>(a, b, self.cutoff))
    }
    fn v_scale(&self, s: &Pz<1>, v: &Pz<3>) -> Pz<3> {
        self.r(product_with_cutoff::<1, 3, 3, ScalarLeft>(s, v, self.cutoff))
    }
    fn s_times_const_v(&self, s: &Pz<1>, v: Vec3) -> Pz<3> {
        s.outer_intervals(&v.map(Interval::point))
    }
    fn v_dot_const(&self, v: &Pz<3>, a: Vec3) -> Pz<1> {
        self.r(v.dot(&Pz::constant(a)))
    }
    fn m_vec(&self, m: &Pz<9>, v: &Pz<3>) -> Pz<3> {
        self.r(product_with_cutoff::<9, 3, 3, MatVec>(m, v, self.cutoff))
    }
    fn mt_vec(&self, m: &Pz<9>, v: &Pz<3>) -> Pz<3> {
        self.r(product_with_cutoff::<9, 3, 3, MatTVec>(m, v, self.cutoff))
    }
    fn const_m_vec(&self, c: &Mat3, v: &Pz<3>) -> Pz<3> {
        self.r(Pz::constant(flat(c)).mul_vec(v))
    }
    fn const_mt_vec(&self, c: &Mat3, v: &Pz<3>) -> Pz<3> {
        self.r(Pz::constant(flat_t(c)).mul_vec(v))
    }
    fn rotation(&self, axis: Vec3, q: &Pz<1>, joint: usize) -> Pz<9> {
        // Remainders kept as indeterminates get one per joint and function
        // (Taylor #2j for sin, #2j+1 for cos), never shared between joints.
        let own = |o: &TaylorOptions, which: u32| match o.remainder {
            RemainderAs::Indeterminate(_) => TaylorOptions { remainder: RemainderAs::Indeterminate(IndetId::new(IndetKind::Taylor, 2 * joint as u32 + which)), ..*o },
            RemainderAs::Independent => *o,
        };
        self.r(q.rotation(axis, &own(&self.sin, 0), &own(&self.cos, 1)))
    }
    fn s_param(&self, x: Interval) -> Pz<1> {
        boxed([x])
    }
    fn v_param(&self, v: &IVec3) -> Pz<3> {
        boxed(v.0)
    }
    fn m_param(&self, m: &IMat3) -> Pz<9> {
        boxed(std::array::from_fn(|k| m.0[k / 3][k % 3]))
    }
}
