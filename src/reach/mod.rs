//! Layer 7: reachable sets of one planning iteration.

mod iteration;
mod occupancy_screen;
mod occupancy;

pub use occupancy_screen::boxes_near_obstacles;
pub use occupancy::{occupancy, occupancy_of_group, GroupMember, Occupancy};
pub use iteration::{forward_occupancy, reach_iteration, reach_iteration_among, reach_iteration_coarse_first, CoarseFirst, ContactWrench, IntervalReach, ReachSet, ReachSettings};
