//! Layer 2: sparse polynomial zonotopes over named indeterminates, sound in
//! IEEE-754 arithmetic (every coefficient rounding is absorbed into the
//! remainder). One operation per file; each has its proof in `proofs/`.

mod indet;
mod exponent;
mod coeff;
#[allow(clippy::module_inception)]
mod pz;
mod sum;
mod scale;
mod product;
mod transpose;
mod bounds;
mod slice;
mod restrict;
mod reduce;
mod taylor;
mod rotation;

pub use coeff::{Bilinear, Cross, Dot, MatMat, MatTVec, MatVec, ScalarLeft};
pub use exponent::MAX_DEGREE;
pub use indet::{IndetId, IndetKind, IndetRegistry};
pub use product::{product, product_with_cutoff};
pub use pz::{IntervalAs, LaneMask, Pz, PzMat3, PzScalar, PzVec3};
pub use reduce::ReduceOptions;
pub use slice::SliceK;
pub use taylor::{RemainderAs, TaylorOptions};
