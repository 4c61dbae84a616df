//! High-level planners: each planning iteration asks one for a waypoint, and
//! the trajectory optimiser minimises the distance of the plan's position at
//! `t_p` to it (MATH §8). Two kinds: a straight line in joint space
//! ([`StraightLine`]) and a shortest path over a graph of level-tray
//! configurations with the world's obstacles removed ([`GraphPlanner`]).

mod graph;
pub mod level;
mod straight_line;

pub use graph::{GraphPlanner, GraphSettings, GraphStats, Roadmap};
pub use level::{joint_diff, joint_distance, wrap_angle, LevelSampler, LevelSettings};
pub use straight_line::StraightLine;

/// Gives the next waypoint toward the goal from the current configuration.
pub trait HighLevelPlanner: Send {
    /// A configuration to steer toward; continuous joints are expressed near
    /// `q_current` (never more than π away).
    fn waypoint(&mut self, q_current: &[f64], goal: &[f64]) -> Vec<f64>;
    fn name(&self) -> &'static str;
}
