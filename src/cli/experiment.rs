//! `waitr experiment`: the paper's Table II in one command, and
//! `waitr merge`: shards combined into the files one run writes.

use super::args::{bad_input, ModelArgs};
use crate::control::TrackingBounds;
use crate::experiment::{read_summaries, run_experiment, summarise, write_reports, ExperimentOptions, MethodSpec, TrialOptions, WorldSettings};
use crate::planner::hlp::GraphSettings;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ExperimentArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[arg(long, default_value_t = 100)]
    pub trials: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Comma-separated METHOD-HLP names.
    #[arg(long, default_value = "waitr-sl,waitr-gb,armour-gb")]
    pub methods: String,
    /// `I/N`: run the trials with `trial % N == I`.
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    #[arg(long, default_value = "experiment-out")]
    pub out: PathBuf,
    /// Keep the trials already written in `--out` and run only the rest.
    #[arg(long)]
    pub resume: bool,
    /// Planning iterations per trial before it gives up (then brakes to a stop).
    #[arg(long = "max-iterations", default_value_t = 100)]
    pub max_iterations: usize,
    /// Obstacles per world.
    #[arg(long, default_value_t = 10)]
    pub obstacles: usize,
    /// Starts and goals the robust controller can hold with at most this
    /// share of every torque limit (`inf` skips the test).
    #[arg(long = "hold-factor", default_value_t = 0.9)]
    pub hold_factor: f64,
    /// The simulator's Runge–Kutta method: midpoint (two stages) or rk4.
    #[arg(long, default_value = "midpoint")]
    pub integrator: String,
    /// Also write every trial's `trajectory.json` (large).
    #[arg(long)]
    pub trajectories: bool,
    #[arg(long = "graph-cache", default_value = ".waitr-cache/roadmap.json")]
    pub graph_cache: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[arg(long)]
    pub json: bool,
}

fn parse_shard(s: &str) -> crate::Result<(usize, usize)> {
    let bad = || crate::Error::input(format!("--shard: '{s}' must be I/N with 0 <= I < N"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

pub fn run(a: &ExperimentArgs) -> ExitCode {
    let run = || -> crate::Result<crate::experiment::Results> {
        let model = a.model.load()?;
        if !model.has_object() {
            return Err(crate::Error::input(format!("{}: the model has no object; the experiment needs one", model.source)));
        }
        let methods = a.methods.split(',').map(|m| MethodSpec::parse(m.trim())).collect::<crate::Result<Vec<_>>>()?;
        if a.trials == 0 || a.max_iterations == 0 {
            return Err(crate::Error::input("--trials and --max-iterations must be at least 1"));
        }
        let bounds = TrackingBounds::certified(&model)?;
        let mut trial = TrialOptions { record_trajectory: a.trajectories, ..TrialOptions::default() };
        trial.integrator = crate::sim::Integrator::parse(&a.integrator, "--integrator")?;
        trial.trial.max_iterations = a.max_iterations;
        // Wall-clock limits would make outcomes depend on machine load;
        // iterations have deterministic budgets and their times are reported.
        trial.time_limit = Some(std::time::Duration::from_secs(60));
        let world = WorldSettings { obstacles: a.obstacles, hold_factor: a.hold_factor, ..WorldSettings::default() };
        world.check().map_err(|e| crate::Error::input(format!("--obstacles/--hold-factor: {}", e.message().trim_start_matches("world settings: "))))?;
        let opts = ExperimentOptions { trials: a.trials, seed: a.seed, methods, shard: parse_shard(&a.shard)?, out: a.out.clone(), world, trial, resume: a.resume, graph_cache: a.graph_cache.clone(), graph: GraphSettings::default() };
        let bar = (!a.quiet && !a.json).then(|| {
            let b = indicatif::ProgressBar::new(0);
            b.set_style(indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} trials (eta {eta})").expect("template").progress_chars("=> "));
            b
        });
        let progress = |done: usize, total: usize| {
            if let Some(b) = &bar {
                b.set_length(total as u64);
                b.set_position(done as u64);
            }
        };
        let r = run_experiment(&model, &bounds, &opts, &progress);
        if let Some(b) = &bar {
            b.finish_and_clear();
        }
        r
    };
    match run() {
        Ok(r) => {
            report(&r, a.json, &a.out);
            if r.summary.iter().any(|m| m.method.starts_with("waitr") && m.violations > 0) {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => bad_input(&e),
    }
}

fn report(r: &crate::experiment::Results, json: bool, out: &std::path::Path) {
    if json {
        println!("{}", serde_json::to_string(r).expect("results serialise"));
        return;
    }
    println!("{:10} {:>6} {:>6} {:>10} {:>10} {:>16}", "method", "trials", "goals", "safe stops", "violations", "median plan (s)");
    for m in &r.summary {
        println!("{:10} {:>6} {:>6} {:>10} {:>10} {:>16.3}", m.method, m.trials, m.goals, m.safe_stops, m.violations, m.planning_time.median);
    }
    println!("wrote {}/results.json, table.md, plots/ in {:.0} s", out.display(), r.wall_time);
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Output directories of the shards.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
}

/// Copy `from` into `to` recursively (trial directories of a shard).
fn copy_tree(from: &std::path::Path, to: &std::path::Path) -> crate::Result<()> {
    let io = |p: &std::path::Path, e: std::io::Error| crate::Error::io(format!("{}: {e}", p.display()));
    std::fs::create_dir_all(to).map_err(|e| io(to, e))?;
    for entry in std::fs::read_dir(from).map_err(|e| io(from, e))? {
        let entry = entry.map_err(|e| io(from, e))?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if src.is_dir() {
            copy_tree(&src, &dst)?;
        } else if src.extension().is_none_or(|e| e != "tmp") {
            std::fs::copy(&src, &dst).map_err(|e| io(&src, e))?;
        }
    }
    Ok(())
}

pub fn run_merge(a: &MergeArgs) -> ExitCode {
    let run = || -> crate::Result<crate::experiment::Results> {
        let mut all = Vec::new();
        let mut seed = None;
        let (mut wall, mut jobs_run) = (0.0, 0);
        let mut graph = None;
        for d in &a.dirs {
            let text = std::fs::read_to_string(d.join("results.json")).map_err(|e| crate::Error::input(format!("{}: cannot read results.json: {e}", d.display())))?;
            let r: crate::experiment::Results = serde_json::from_str(&text).map_err(|e| crate::Error::input(format!("{}/results.json: invalid: {e}", d.display())))?;
            if *seed.get_or_insert(r.seed) != r.seed {
                return Err(crate::Error::input(format!("{}: seed {} differs from the other shards' {}", d.display(), r.seed, seed.unwrap())));
            }
            wall += r.wall_time;
            jobs_run += r.jobs_run;
            graph = graph.or(r.graph);
            for s in read_summaries(d)? {
                if all.iter().any(|o: &crate::experiment::TrialSummary| o.method == s.method && o.trial == s.trial) {
                    return Err(crate::Error::input(format!("{}: trial {} of {} is also in another shard", d.display(), s.trial, s.method)));
                }
                all.push(s);
            }
            if d.join("trials").is_dir() && d != &a.out {
                copy_tree(&d.join("trials"), &a.out.join("trials"))?;
            }
        }
        all.sort_by(|x, y| (x.method.as_str(), x.trial).cmp(&(y.method.as_str(), y.trial)));
        let results = summarise(&all, seed.unwrap_or(0), wall, jobs_run, graph);
        write_reports(&a.out, &results, &all)?;
        Ok(results)
    };
    match run() {
        Ok(r) => {
            report(&r, a.json, &a.out);
            ExitCode::SUCCESS
        }
        Err(e) => bad_input(&e),
    }
}
