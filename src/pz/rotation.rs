//! Rotation matrix of a revolute joint about a constant axis `a` by a PZ
//! angle `q`: Rodrigues' formula `R = I + sin q · K + (1 − cos q) · K²` with
//! `K = a^×`, i.e. `R = (I + K²) + sin q · K − cos q · K²`. `K²` is formed in
//! interval arithmetic, so an axis that is not a coordinate axis adds only its
//! rounding to the remainder. Proof: `proofs/pz_rotation.md`.

use super::taylor::TaylorOptions;
use super::Pz;
use crate::interval::{IMat3, IVec3};

fn flat(m: &IMat3) -> [crate::interval::Interval; 9] {
    std::array::from_fn(|k| m.0[k / 3][k % 3])
}

impl Pz<1> {
    /// Enclosure of `{R(a, q) : q ∈ self}` (row-major 3×3) for the rotation
    /// about the axis `a` (which the caller has normalised; the formula is the
    /// one the numeric code evaluates for the same `a`). The sine and cosine use
    /// `sin_opts` and `cos_opts` (one remainder indeterminate for both falls
    /// back to independent remainders: [`super::RemainderAs`]).
    ///
    /// # Panics
    /// If `axis` is not finite.
    #[track_caller]
    pub fn rotation(&self, axis: [f64; 3], sin_opts: &TaylorOptions, cos_opts: &TaylorOptions) -> Pz<9> {
        let k = IMat3::skew(IVec3::from_f64(axis));
        let k2 = k.mul_mat(k);
        let base = IMat3::IDENTITY + k2;
        let (s, c) = self.sin_cos(sin_opts, cos_opts);
        let constant = Pz::<1>::scalar(1.0).outer_intervals(&flat(&base));
        let sin_part = s.outer_intervals(&flat(&k));
        let cos_part = c.outer_intervals(&flat(&k2));
        constant.add(&sin_part).sub(&cos_part)
    }
}
