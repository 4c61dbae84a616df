//! Layer 6: parameterized plans and their enclosures.

mod enclosure;
mod extrema;
mod interval_eval;
mod plan;

pub use enclosure::{enclose_interval, enclose_span, enclose_span_positions, span_times, TrajectoryEnclosure};
pub use extrema::{position_extrema, velocity_extrema, Extremum};
pub use interval_eval::{enclose_plan_interval, ExactPlan, PlanEnclosure};
pub use plan::{poly3, DesiredState, Plan, PlanSettings, A, B, C};
