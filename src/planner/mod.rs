//! Layer 8: trajectory optimisation (Alg. 2), the receding-horizon loop with
//! braking (Alg. 3), the ARMOUR baseline (the same planner without the
//! contact constraints), and the high-level planners.

pub mod hlp;
mod iteration;
mod problem;
mod receding;
mod solver;

pub use iteration::{ContactSets, IterationOutcome, Method, Planner, PlannerSettings};
pub use hlp::wrap_angle;
pub use problem::{Objective, PlanningProblem, Rejection};
pub use receding::{at_goal, run_trial, Executor, NominalExecutor, Outcome, TrialRecord, TrialSettings};
pub use solver::{OpenSolver, Solver, SolverOutcome};
