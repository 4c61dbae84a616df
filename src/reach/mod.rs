//! Layer 7: reachable sets of one planning iteration.

mod iteration;
mod occupancy;

pub use occupancy::{occupancy, Occupancy};
pub use iteration::{reach_iteration, IntervalReach, ReachSet, ReachSettings};
