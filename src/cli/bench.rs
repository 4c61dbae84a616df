//! `waitr bench`: planning-iteration timing on standard worlds. Runs the
//! WAITR planner (or the ARMOUR baseline) with the straight-line HLP on the
//! worlds of seeds `0..worlds` (each executed on the nominal model, so only
//! planning is timed), and records median, 95th percentile and maximum of
//! the per-iteration planning time with the machine and date.

use super::args::{bad_input, machine, today, ModelArgs};
use crate::control::TrackingBounds;
use crate::experiment::{random_world, trial_seed, write_atomic, TimeStats, WorldSettings};
use crate::planner::hlp::StraightLine;
use crate::planner::{run_trial, Method, NominalExecutor, Planner, PlannerSettings, TrialSettings};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Standard worlds: the experiment's worlds of trials `0..worlds` (seed 0).
    #[arg(long, default_value_t = 5)]
    pub worlds: usize,
    /// Planning iterations per world at most.
    #[arg(long, default_value_t = 20)]
    pub iterations: usize,
    /// `waitr`, or `armour` (the baseline without contact constraints).
    #[arg(long, default_value = "waitr")]
    pub method: String,
    /// Where `planner.md` and `planner.json` go (`planner-armour.*` for
    /// `--method armour`).
    #[arg(long, default_value = "reports/bench")]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &BenchArgs) -> ExitCode {
    let run = || -> crate::Result<(serde_json::Value, &str)> {
        let model = a.model.load()?;
        if !model.has_object() {
            return Err(crate::Error::input(format!("{}: the model has no object; bench needs one", model.source)));
        }
        let (method, label, stem) = match a.method.as_str() {
            "waitr" => (Method::Waitr, "WAITR", "planner"),
            "armour" => (Method::Armour, "ARMOUR", "planner-armour"),
            other => return Err(crate::Error::input(format!("--method: '{other}' must be waitr or armour"))),
        };
        if a.worlds == 0 || a.iterations == 0 {
            return Err(crate::Error::input("--worlds and --iterations must be at least 1"));
        }
        let bounds = TrackingBounds::certified(&model)?;
        let (mut total, mut reach, mut opt) = (Vec::new(), Vec::new(), Vec::new());
        let mut per_world = Vec::new();
        for w in 0..a.worlds {
            let world = random_world(&model, trial_seed(0, w), &WorldSettings::default())?;
            let mut s = PlannerSettings::for_model(&model, method);
            s.time_limit = Some(std::time::Duration::from_secs(60));
            let planner = Planner::new(&model, bounds, s, world.obstacles.clone());
            let settings = TrialSettings { max_iterations: a.iterations, ..TrialSettings::default() };
            let rec = run_trial(&planner, &world.start, &world.goal, &mut StraightLine::with_default_step(&model), &mut NominalExecutor::default(), &settings)?;
            let t: Vec<f64> = rec.certificates.iter().map(|c| c.timings.total).collect();
            total.extend(&t);
            reach.extend(rec.certificates.iter().map(|c| c.timings.reach));
            opt.extend(rec.certificates.iter().map(|c| c.timings.optimise));
            per_world.push(serde_json::json!({"world": w, "iterations": t.len(), "planning_time": TimeStats::of(&t)}));
        }
        let (t, r, o) = (TimeStats::of(&total), TimeStats::of(&reach), TimeStats::of(&opt));
        let doc = serde_json::json!({"machine": machine(), "date": today(), "method": a.method, "worlds": a.worlds, "iterations": total.len(), "planning_time": t, "reach_time": r, "optimise_time": o, "per_world": per_world, "t_p": 1.0});
        let md = format!(
            "# Planner benchmark (`waitr bench`)\n\nMachine: {}. Date: {}. {} + straight-line HLP on the experiment's worlds of trials 0–{} (seed 0), at most {} iterations each, executed on the nominal model; {} planning iterations in all. Times per iteration, wall clock, both cores (rayon over time intervals).\n\n| part | median | 95th percentile | max |\n|---|---|---|---|\n| whole iteration (reachable sets, constraints, optimisation, re-check, certificate) | {:.3} s | {:.3} s | {:.3} s |\n| reachable sets ({}) and constraint construction | {:.3} s | {:.3} s | {:.3} s |\n| optimisation | {:.3} s | {:.3} s | {:.3} s |\n\n{}\n",
            machine(), today(), label, a.worlds - 1, a.iterations, total.len(),
            t.median,
            t.p95,
            t.max,
            if method == Method::Waitr { "contact wrench, input, occupancy" } else { "input, occupancy; no contact wrench" },
            r.median,
            r.p95,
            r.max,
            o.median,
            o.p95,
            o.max,
            if method == Method::Waitr { "Target of issue 7: median ≤ 0.10 s and maximum ≤ t_p = 1 s." } else { "The ARMOUR baseline, for comparison with WAITR's `planner.md` (issue 7's target is WAITR's)." }
        );
        write_atomic(&a.out.join(format!("{stem}.json")), &serde_json::to_string_pretty(&doc).expect("json"))?;
        write_atomic(&a.out.join(format!("{stem}.md")), &md)?;
        Ok((doc, stem))
    };
    match run() {
        Ok((doc, stem)) => {
            if a.json {
                println!("{doc}");
            } else {
                let t = &doc["planning_time"];
                println!("{} iterations: median {:.3} s, p95 {:.3} s, max {:.3} s; wrote {}/{}.md", doc["iterations"], t["median"].as_f64().unwrap_or(f64::NAN), t["p95"].as_f64().unwrap_or(f64::NAN), t["max"].as_f64().unwrap_or(f64::NAN), a.out.display(), stem);
            }
            ExitCode::SUCCESS
        }
        Err(e) => bad_input(&e),
    }
}
