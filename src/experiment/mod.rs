//! Layer 9: experiments — random worlds (trials, outcome counting and
//! sharding come with the experiment runner).

mod run;
mod trial;
pub mod world;

pub use run::{read_summaries, run_experiment, summarise, trial_seed, write_atomic, write_reports, ExperimentOptions, MethodSummary, Results, TrialRow, RESULTS_FORMAT};
pub use trial::{run_one, trial_true_system, Hlp, MethodSpec, SimulationSettings, TimeStats, TrialOptions, TrialOutput, TrialSummary, Violation, SUMMARY_FORMAT};
pub use world::{random_world, random_world_held, World, WorldSettings, WORLD_FORMAT};
