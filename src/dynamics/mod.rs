//! Layer 5: dynamics algorithms, one per file, generic over the number type
//! where that makes sense (Pinocchio's layout).

mod rnea;
mod crba;
mod forward;
mod kinematics;
mod eigen_bound;
mod eigen_cache;

pub use crba::{crba, mass_matrix};
pub use eigen_bound::{certify_eigen_bounds, interval_cholesky_succeeds, structural_bounds, EigenBound, EigenBoundOptions};
pub use eigen_cache::{eigen_bounds_cached, CacheStatus, EigenCertificate, BUILTIN_CACHE, FORMAT as EIGEN_FORMAT};
pub use kinematics::{frame_poses, frame_poses_in, FramePose};
pub use forward::{bias_forces, forward_dynamics, gravity_torques};
pub use rnea::{object_wrench, object_wrench_and_rotations, rnea, rnea_shared_kinematics, RneaInput, RneaOutput};
