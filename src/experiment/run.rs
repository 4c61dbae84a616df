//! The paper's experiment (WAITR §V-C, Table II): trials over random worlds
//! for every method, in parallel, deterministic for a seed whatever the
//! thread count (each trial's world and true system depend only on the seed
//! and the trial number; wall-clock limits are set so that they do not bind,
//! see `ExperimentOptions::time_limit`), sharded, resumable, and merged.
//!
//! Layout of an output directory:
//! `results.json`, `table.md`, `plots/*.svg`, and per trial
//! `trials/<method>/<trial>/{summary.json, certificates.jsonl}` (plus
//! `trajectory.json` when asked). A trial's `summary.json` is written last
//! and atomically, so a directory can be resumed from whatever summaries
//! exist.

use super::trial::{run_one, trial_true_system, Hlp, MethodSpec, TrialOptions, TrialSummary};
use super::world::{random_world_held, WorldSettings};
use crate::control::TrackingBounds;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::planner::hlp::{GraphPlanner, GraphSettings, GraphStats};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Everything `waitr experiment` needs.
#[derive(Clone, Debug)]
pub struct ExperimentOptions {
    pub trials: usize,
    pub seed: u64,
    pub methods: Vec<MethodSpec>,
    /// `(i, n)`: run the trials with `trial % n == i`.
    pub shard: (usize, usize),
    pub out: PathBuf,
    pub world: WorldSettings,
    pub trial: TrialOptions,
    /// Skip trials whose `summary.json` already exists.
    pub resume: bool,
    /// Where the roadmap of the graph planner is cached.
    pub graph_cache: PathBuf,
    pub graph: GraphSettings,
}

/// The seed of trial `t`'s world (and true system).
pub fn trial_seed(seed: u64, trial: usize) -> u64 {
    // SplitMix64 of (seed, trial): distinct, well-mixed seeds per trial.
    let mut z = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (trial as u64).wrapping_add(0x6a09_e667_f3bc_c909);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One row of `results.json`'s `trials`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRow {
    pub method: String,
    pub trial: usize,
    pub seed: u64,
    pub outcome: String,
    pub violation: Option<super::trial::Violation>,
    pub iterations: usize,
    pub planning_time: super::trial::TimeStats,
    /// The trial's own wall-clock time (s); 0 in files written before it
    /// was recorded.
    #[serde(default)]
    pub wall_time: f64,
    /// Of it, the time spent simulating (s); 0 in files written before it
    /// was recorded.
    #[serde(default)]
    pub simulation_time: f64,
}

/// Outcome counts of one method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodSummary {
    pub method: String,
    pub trials: usize,
    pub goals: usize,
    pub safe_stops: usize,
    pub violations: usize,
    /// Violations by kind.
    pub violation_kinds: std::collections::BTreeMap<String, usize>,
    /// Over every planning iteration of the method's trials (s).
    pub planning_time: super::trial::TimeStats,
    pub iterations: usize,
    pub overruns: usize,
    pub worst_tracking_ratio: f64,
}

/// `results.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Results {
    pub format: String,
    pub seed: u64,
    pub trials: Vec<TrialRow>,
    pub summary: Vec<MethodSummary>,
    /// Wall-clock time (s) of the invocation(s) that wrote this file, and the
    /// roadmap build, if any.
    pub wall_time: f64,
    pub graph: Option<GraphStats>,
    /// How many of the trials those invocations ran; the others were kept
    /// from earlier ones (`--resume`). 0 in files written before it was recorded.
    #[serde(default)]
    pub jobs_run: usize,
    /// The distinct simulation settings of the trials (one, unless shards or
    /// resumed runs used different ones); empty in files written before it was
    /// recorded.
    #[serde(default)]
    pub simulation: Vec<super::trial::SimulationSettings>,
}

pub const RESULTS_FORMAT: &str = "waitr-results/1";

fn trial_dir(out: &Path, method: &str, trial: usize) -> PathBuf {
    out.join("trials").join(method).join(format!("{trial:04}"))
}

/// Write `text` to `path` through a temporary file and a rename, so that a
/// reader never sees a partial file.
///
/// # Errors
/// `Io` naming the path.
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(format!("{}: cannot create: {e}", dir.display())))?;
    }
    let tmp = path.with_extension(format!("{}.tmp", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    std::fs::write(&tmp, text).map_err(|e| Error::io(format!("{}: cannot write: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(format!("{}: cannot rename: {e}", path.display())))
}

/// Read every trial summary under `dir/trials`.
///
/// # Errors
/// `Input` for a summary that does not parse.
pub fn read_summaries(dir: &Path) -> Result<Vec<TrialSummary>> {
    let mut out = Vec::new();
    let root = dir.join("trials");
    let Ok(methods) = std::fs::read_dir(&root) else { return Ok(out) };
    for m in methods.flatten() {
        let Ok(trials) = std::fs::read_dir(m.path()) else { continue };
        for t in trials.flatten() {
            let p = t.path().join("summary.json");
            if let Ok(text) = std::fs::read_to_string(&p) {
                let s: TrialSummary = serde_json::from_str(&text).map_err(|e| Error::input(format!("{}: invalid trial summary: {e}", p.display())))?;
                out.push(s);
            }
        }
    }
    out.sort_by(|a, b| (a.method.as_str(), a.trial).cmp(&(b.method.as_str(), b.trial)));
    Ok(out)
}

/// Counts and statistics from trial summaries, methods in `order` first.
pub fn summarise(summaries: &[TrialSummary], seed: u64, wall_time: f64, jobs_run: usize, graph: Option<GraphStats>) -> Results {
    let mut methods: Vec<String> = Vec::new();
    for s in summaries {
        if !methods.contains(&s.method) {
            methods.push(s.method.clone());
        }
    }
    let summary = methods
        .iter()
        .map(|m| {
            let ts: Vec<&TrialSummary> = summaries.iter().filter(|s| &s.method == m).collect();
            let count = |o: &str| ts.iter().filter(|s| s.outcome == o).count();
            let mut kinds = std::collections::BTreeMap::new();
            for s in &ts {
                if let Some(v) = &s.violation {
                    *kinds.entry(v.kind.clone()).or_insert(0) += 1;
                }
            }
            let times: Vec<f64> = ts.iter().flat_map(|s| s.planning_times.iter().copied()).collect();
            MethodSummary {
                method: m.clone(),
                trials: ts.len(),
                goals: count("goal"),
                safe_stops: count("safe_stop"),
                violations: count("violation"),
                violation_kinds: kinds,
                planning_time: super::trial::TimeStats::of(&times),
                iterations: times.len(),
                overruns: ts.iter().map(|s| s.overruns).sum(),
                worst_tracking_ratio: ts.iter().map(|s| s.worst_tracking_ratio).fold(0.0, f64::max),
            }
        })
        .collect();
    let trials = summaries
        .iter()
        .map(|s| TrialRow { method: s.method.clone(), trial: s.trial, seed: s.seed, outcome: s.outcome.clone(), violation: s.violation.clone(), iterations: s.iterations, planning_time: s.planning_time, wall_time: s.wall_time, simulation_time: s.simulation_wall_time.unwrap_or(0.0) })
        .collect();
    let mut simulation = Vec::new();
    for s in summaries {
        let settings = super::trial::SimulationSettings::of(s);
        if !simulation.contains(&settings) {
            simulation.push(settings);
        }
    }
    Results { format: RESULTS_FORMAT.into(), seed, trials, summary, wall_time, graph, jobs_run, simulation }
}

/// Write `results.json`, `table.md` and the plots for `summaries`.
///
/// # Errors
/// `Io` on write failures.
pub fn write_reports(out: &Path, results: &Results, summaries: &[TrialSummary]) -> Result<()> {
    write_atomic(&out.join("results.json"), &serde_json::to_string_pretty(results).expect("results serialise"))?;
    write_atomic(&out.join("table.md"), &crate::report::table_markdown(results))?;
    crate::report::write_plots(&out.join("plots"), results, summaries)
}

/// Jobs in increasing order of this rank take decreasing time on average
/// (the committed experiment: straight-line WAITR trials took about twice
/// as long as graph ones, which took longer than ARMOUR's).
fn expected_cost_rank(spec: MethodSpec) -> u8 {
    u8::from(spec.hlp != Hlp::Sl) + u8::from(spec.method != crate::planner::Method::Waitr)
}

/// Run the experiment; `progress` is called after each finished trial with
/// `(done, total)`.
///
/// # Errors
/// Bad options (`Input`), planner errors, or write failures.
pub fn run_experiment(model: &Model, bounds: &TrackingBounds, opts: &ExperimentOptions, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Results> {
    let t0 = std::time::Instant::now();
    let (shard, shards) = opts.shard;
    if shards == 0 || shard >= shards {
        return Err(Error::input(format!("--shard: {}/{} must be I/N with 0 <= I < N", shard, shards)));
    }
    let graph = if opts.methods.iter().any(|m| m.hlp == Hlp::Gb) { Some(GraphPlanner::load_or_build(model, &opts.graph_cache, &opts.graph)?) } else { None };
    let jobs: Vec<(usize, MethodSpec)> = (0..opts.trials).filter(|t| t % shards == shard).flat_map(|t| opts.methods.iter().map(move |m| (t, *m))).collect();
    let todo: Vec<(usize, MethodSpec)> = jobs.iter().copied().filter(|(t, m)| !(opts.resume && trial_dir(&opts.out, &m.name(), *t).join("summary.json").exists())).collect();
    if opts.resume && todo.len() < jobs.len() {
        // A resumed run keeps earlier trials only if they were simulated alike.
        let wanted = opts.trial.simulation();
        if let Some(s) = read_summaries(&opts.out)?.iter().find(|s| jobs.iter().any(|(t, m)| *t == s.trial && m.name() == s.method) && super::trial::SimulationSettings::of(s) != wanted) {
            let path = trial_dir(&opts.out, &s.method, s.trial).join("summary.json");
            return Err(Error::input(format!("--resume: {}: simulation: {} there, {} in this run", path.display(), super::trial::SimulationSettings::of(s), wanted)));
        }
    }
    let done = std::sync::atomic::AtomicUsize::new(jobs.len() - todo.len());
    let total = jobs.len();
    progress(done.load(std::sync::atomic::Ordering::Relaxed), total);
    // The shard's first trial of each method also records its motion, for
    // the plot of certified bounds against true values (Fig. 3).
    let first = jobs.first().map(|j| j.0);
    let run_job = |trial: usize, spec: MethodSpec| -> Result<()> {
        let seed = trial_seed(opts.seed, trial);
        let world = random_world_held(model, Some(bounds), seed, &opts.world)?;
        let sys = trial_true_system(model, seed, trial);
        let mut topts = opts.trial.clone();
        topts.record_trajectory |= Some(trial) == first;
        let out = run_one(model, bounds, &world, spec, trial, graph.as_ref().map(|g| &g.0), &sys, &topts)?;
        let dir = trial_dir(&opts.out, &spec.name(), trial);
        if Some(trial) == first {
            let series = crate::report::constraint_series(model, &sys, &out.certificates, &out.trajectory, 10);
            crate::report::write_constraint_plot(&opts.out.join("plots").join(format!("constraints_{}.svg", spec.name())), &format!("{} trial {trial}", spec.name()), &series)?;
        }
        write_atomic(&dir.join("certificates.jsonl"), &crate::certificate::Certificate::to_jsonl(&out.certificates))?;
        if opts.trial.record_trajectory {
            write_atomic(&dir.join("trajectory.json"), &crate::report::trajectory_json(&out.trajectory))?;
        }
        write_atomic(&dir.join("summary.json"), &serde_json::to_string_pretty(&out.summary).expect("summary serialises"))?;
        let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(d, total);
        Ok(())
    };
    // The jobs that take longest on average go first, and each worker takes
    // the next job as it becomes free, so the last ones to finish are short
    // and the run does not end on one long trial with the other core idle.
    // Each job has its own seed and files: the results do not depend on the
    // order.
    let mut order: Vec<usize> = (0..todo.len()).collect();
    order.sort_by_key(|&i| (expected_cost_rank(todo[i].1), i));
    let (next, failed) = (std::sync::atomic::AtomicUsize::new(0), std::sync::atomic::AtomicBool::new(false));
    (0..rayon::current_num_threads()).into_par_iter().try_for_each(|_| -> Result<()> {
        while !failed.load(std::sync::atomic::Ordering::Relaxed) {
            let Some(&j) = order.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed)) else { break };
            let (trial, spec) = todo[j];
            run_job(trial, spec).inspect_err(|_| failed.store(true, std::sync::atomic::Ordering::Relaxed))?;
        }
        Ok(())
    })?;
    let summaries: Vec<TrialSummary> = read_summaries(&opts.out)?.into_iter().filter(|s| s.trial < opts.trials && s.trial % shards == shard && opts.methods.iter().any(|m| m.name() == s.method)).collect();
    let results = summarise(&summaries, opts.seed, t0.elapsed().as_secs_f64(), todo.len(), graph.map(|g| g.1));
    write_reports(&opts.out, &results, &summaries)?;
    Ok(results)
}
