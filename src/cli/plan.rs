//! `waitr plan --world FILE`: one trial. Plans with WAITR or the ARMOUR
//! baseline, executes every plan on the closed-loop simulator of the true
//! system, and writes `certificates.jsonl`, `trajectory.json` and
//! `summary.json` to `--out`.

use super::args::{bad_input, ModelArgs};
use crate::control::TrackingBounds;
use crate::experiment::{run_one, trial_true_system, write_atomic, Hlp, MethodSpec, TrialOptions, World};
use crate::planner::hlp::{GraphPlanner, GraphSettings};
use crate::planner::Method;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The world (start, goal, obstacles), as written by `waitr world`.
    #[arg(long)]
    pub world: PathBuf,
    /// `waitr` (all constraints) or `armour` (no contact constraints).
    #[arg(long, default_value = "waitr")]
    pub method: String,
    /// High-level planner: `sl` (straight line) or `gb` (graph).
    #[arg(long, default_value = "sl")]
    pub hlp: String,
    /// Output directory.
    #[arg(long, default_value = "plan-out")]
    pub out: PathBuf,
    /// Planning iterations before giving up (then brake to a stop).
    #[arg(long = "max-iterations", default_value_t = 100)]
    pub max_iterations: usize,
    /// Wall-clock limit of one planning iteration in seconds (default: t_p,
    /// the real-time budget); when it passes, the iteration brakes.
    #[arg(long = "time-limit")]
    pub time_limit: Option<f64>,
    /// Where the graph planner's roadmap is cached.
    #[arg(long = "graph-cache", default_value = ".waitr-cache/roadmap.json")]
    pub graph_cache: PathBuf,
    /// The simulator's Runge–Kutta method: midpoint (two stages) or rk4.
    #[arg(long, default_value = "midpoint")]
    pub integrator: String,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &PlanArgs) -> ExitCode {
    let run = || -> crate::Result<serde_json::Value> {
        let model = a.model.load()?;
        if !model.has_object() {
            return Err(crate::Error::input(format!("{}: the model has no object; plan needs one (see --object-link)", model.source)));
        }
        let method = match a.method.as_str() {
            "waitr" => Method::Waitr,
            "armour" => Method::Armour,
            other => return Err(crate::Error::input(format!("--method: '{other}' must be waitr or armour"))),
        };
        let hlp = match a.hlp.as_str() {
            "sl" => Hlp::Sl,
            "gb" => Hlp::Gb,
            other => return Err(crate::Error::input(format!("--hlp: '{other}' must be sl or gb"))),
        };
        if a.max_iterations == 0 {
            return Err(crate::Error::input("--max-iterations: must be at least 1"));
        }
        if let Some(t) = a.time_limit {
            if !(t.is_finite() && t >= 0.0) {
                return Err(crate::Error::input(format!("--time-limit: {t} must be a non-negative number of seconds")));
            }
        }
        let world = World::load(&a.world, &model)?;
        let bounds = TrackingBounds::certified(&model)?;
        let graph = match hlp {
            Hlp::Gb => Some(GraphPlanner::load_or_build(&model, &a.graph_cache, &GraphSettings::default())?.0),
            Hlp::Sl => None,
        };
        let sys = trial_true_system(&model, world.seed, 0);
        let mut opts = TrialOptions { record_trajectory: true, ..TrialOptions::default() };
        opts.integrator = crate::sim::Integrator::parse(&a.integrator, "--integrator")?;
        opts.trial.max_iterations = a.max_iterations;
        opts.time_limit = a.time_limit.map(std::time::Duration::from_secs_f64);
        let out = run_one(&model, &bounds, &world, MethodSpec { method, hlp }, 0, graph.as_ref(), &sys, &opts)?;
        write_atomic(&a.out.join("certificates.jsonl"), &crate::certificate::Certificate::to_jsonl(&out.certificates))?;
        write_atomic(&a.out.join("trajectory.json"), &crate::report::trajectory_json(&out.trajectory))?;
        let summary = serde_json::to_value(&out.summary).expect("summary serialises");
        write_atomic(&a.out.join("summary.json"), &serde_json::to_string_pretty(&summary).expect("json"))?;
        Ok(summary)
    };
    match run() {
        Ok(s) => {
            if a.json {
                println!("{s}");
            } else {
                println!(
                    "{}: {} after {} iterations ({} s simulated); planning time median {:.3} s, max {:.3} s; wrote {}",
                    s["method"].as_str().unwrap_or("?"),
                    s["outcome"].as_str().unwrap_or("?"),
                    s["iterations"],
                    s["sim_time"].as_f64().map_or("?".into(), |t| format!("{t:.2}")),
                    s["planning_time"]["median"].as_f64().unwrap_or(f64::NAN),
                    s["planning_time"]["max"].as_f64().unwrap_or(f64::NAN),
                    a.out.display()
                );
                if let Some(v) = s["violation"].as_object() {
                    println!("violation: {} at t = {}", v["kind"], v["time"]);
                }
            }
            if s["outcome"] == "violation" {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => bad_input(&e),
    }
}
