//! Layer 1: intervals with outward rounding, interval 3-vectors and 3×3 matrices.
//!
//! All rounding decisions live in [`round`]; every other file calls it.

pub mod round;
#[allow(clippy::module_inception)]
mod interval;
mod elementary;
mod vec3;
mod mat3;

pub use elementary::{pi, pio2, sin_cos_point};
pub use interval::Interval;
pub use mat3::IMat3;
pub use vec3::IVec3;
