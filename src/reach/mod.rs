//! Layer 7: reachable sets of one planning iteration.

mod iteration;

pub use iteration::{reach_iteration, IntervalReach, ReachSet, ReachSettings};
