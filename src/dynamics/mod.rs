//! Layer 5: dynamics algorithms, one per file, generic over the number type
//! where that makes sense (Pinocchio's layout).

mod rnea;
mod crba;
mod forward;
mod eigen_bound;

pub use crba::{crba, mass_matrix};
pub use eigen_bound::{certify_eigen_bounds, interval_cholesky_succeeds, EigenBound, EigenBoundOptions};
pub use forward::{bias_forces, forward_dynamics, gravity_torques};
pub use rnea::{rnea, RneaInput, RneaOutput};
