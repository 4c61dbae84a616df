//! One trial: a world, a method (WAITR or the ARMOUR baseline) with a
//! high-level planner, the true system drawn for the trial, the
//! receding-horizon planner executing each plan on the closed-loop simulator,
//! and every step checked on the true model.

use super::world::World;
use crate::certificate::Certificate;
use crate::control::{RobustController, TrackingBounds};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::planner::hlp::{GraphPlanner, HighLevelPlanner, StraightLine};
use crate::planner::{run_trial, Method, Outcome, Planner, PlannerSettings, TrialSettings};
use crate::sim::{check_state, sample_true_system, Integrator, Simulator, StepRecord, TrueParameters, TrueSystem};
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

/// Which high-level planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Hlp {
    /// Straight line in joint space.
    Sl,
    /// Graph over level-tray configurations.
    Gb,
}

/// A method of the experiment: planner and high-level planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MethodSpec {
    pub method: Method,
    pub hlp: Hlp,
}

impl MethodSpec {
    /// `waitr-sl`, `waitr-gb`, `armour-sl`, `armour-gb`.
    pub fn name(&self) -> String {
        format!("{}-{}", self.method.name(), match self.hlp {
            Hlp::Sl => "sl",
            Hlp::Gb => "gb",
        })
    }

    /// # Errors
    /// `Input` for an unknown name.
    pub fn parse(s: &str) -> Result<MethodSpec> {
        let (m, h) = s.split_once('-').ok_or_else(|| Error::input(format!("--methods: '{s}' is not METHOD-HLP (e.g. waitr-gb)")))?;
        let method = match m {
            "waitr" => Method::Waitr,
            "armour" => Method::Armour,
            _ => return Err(Error::input(format!("--methods: '{m}' in '{s}' must be waitr or armour"))),
        };
        let hlp = match h {
            "sl" => Hlp::Sl,
            "gb" => Hlp::Gb,
            _ => return Err(Error::input(format!("--methods: '{h}' in '{s}' must be sl or gb"))),
        };
        Ok(MethodSpec { method, hlp })
    }
}

/// Settings shared by every trial.
#[derive(Clone, Debug)]
pub struct TrialOptions {
    pub trial: TrialSettings,
    /// Simulation (and control) step (s).
    pub dt: f64,
    /// The simulator's Runge–Kutta method.
    pub integrator: Integrator,
    /// Keep the executed motion (for `trajectory.json`).
    pub record_trajectory: bool,
    /// Planner settings are derived from the model; this overrides the
    /// wall-clock limit of an iteration (`None`: `t_p`).
    pub time_limit: Option<std::time::Duration>,
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions { trial: TrialSettings::default(), dt: 1e-3, integrator: Integrator::default(), record_trajectory: false, time_limit: None }
    }
}

/// `violation` of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    pub kind: String,
    pub time: f64,
}

/// Planning-time statistics of a trial (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeStats {
    pub median: f64,
    pub p95: f64,
    pub max: f64,
    pub mean: f64,
}

impl TimeStats {
    pub fn of(times: &[f64]) -> TimeStats {
        if times.is_empty() {
            return TimeStats { median: 0.0, p95: 0.0, max: 0.0, mean: 0.0 };
        }
        let mut t = times.to_vec();
        t.sort_by(f64::total_cmp);
        let q = |p: f64| t[((p * (t.len() - 1) as f64).round() as usize).min(t.len() - 1)];
        TimeStats { median: q(0.5), p95: q(0.95), max: t[t.len() - 1], mean: t.iter().sum::<f64>() / t.len() as f64 }
    }
}

/// `summary.json` of one trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    pub format: String,
    pub method: String,
    pub hlp: Hlp,
    pub trial: usize,
    pub seed: u64,
    pub world: World,
    /// `goal`, `safe_stop` or `violation`.
    pub outcome: String,
    pub violation: Option<Violation>,
    /// Why the trial stopped, when not at the goal.
    pub stop_reason: Option<String>,
    pub iterations: usize,
    pub brakes: usize,
    /// Planning time per iteration (s): every iteration's total.
    pub planning_time: TimeStats,
    pub planning_times: Vec<f64>,
    /// Iterations whose planning took longer than `t_p`.
    pub overruns: usize,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Largest `|q_j − q_d,j| / ε_p` over the trial (must stay below 1).
    pub worst_tracking_ratio: f64,
    pub true_parameters: TrueParameters,
    /// Wall-clock time of the whole trial (s).
    pub wall_time: f64,
    /// Of it, the time spent simulating the true system (s); `None` in
    /// summaries written before it was recorded.
    #[serde(default)]
    pub simulation_wall_time: Option<f64>,
    /// How the true system was integrated; `None` in summaries written before
    /// it was recorded (those used RK4 at 1 ms).
    #[serde(default)]
    pub simulation: Option<SimulationSettings>,
}

/// The simulator's method and step, as `summary.json` and `results.json` record them.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimulationSettings {
    pub integrator: Integrator,
    /// Step (s).
    pub dt: f64,
}

impl SimulationSettings {
    /// What summaries without the field used.
    pub const LEGACY: SimulationSettings = SimulationSettings { integrator: Integrator::Rk4, dt: 1e-3 };

    /// A summary's settings, [`SimulationSettings::LEGACY`] where it has none.
    pub fn of(summary: &TrialSummary) -> SimulationSettings {
        summary.simulation.unwrap_or(Self::LEGACY)
    }
}

impl std::fmt::Display for SimulationSettings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} at {} ms", self.integrator.name(), self.dt * 1e3)
    }
}

impl TrialOptions {
    /// The simulation settings these options run with.
    pub fn simulation(&self) -> SimulationSettings {
        SimulationSettings { integrator: self.integrator, dt: self.dt }
    }
}

pub const SUMMARY_FORMAT: &str = "waitr-trial/1";

/// What a trial produced.
pub struct TrialOutput {
    pub summary: TrialSummary,
    pub certificates: Vec<Certificate>,
    pub trajectory: Vec<StepRecord>,
}

/// The true system of a trial: the same for every method (so methods meet
/// the same physics), vertex samples on even trials, interior ones on odd.
pub fn trial_true_system(model: &Model, seed: u64, trial: usize) -> TrueSystem {
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7275_655f_7379_7374);
    sample_true_system(model, &mut r, trial % 2 == 0)
}

/// Run one trial.
///
/// # Errors
/// Planner errors (the model has no object, wrong lengths).
#[allow(clippy::too_many_arguments)]
pub fn run_one(model: &Model, bounds: &TrackingBounds, world: &World, spec: MethodSpec, trial: usize, graph: Option<&GraphPlanner>, sys: &TrueSystem, opts: &TrialOptions) -> Result<TrialOutput> {
    let t0 = std::time::Instant::now();
    let mut settings = PlannerSettings::for_model(model, spec.method);
    settings.time_limit = opts.time_limit;
    let t_p = settings.reach.plan.t_p;
    let planner = Planner::new(model, *bounds, settings, world.obstacles.clone());
    let mut hlp: Box<dyn HighLevelPlanner> = match (spec.hlp, graph) {
        (Hlp::Gb, Some(g)) => Box::new(g.with_obstacles(&world.obstacles)),
        (Hlp::Gb, None) => return Err(Error::input("the graph high-level planner needs its roadmap")),
        (Hlp::Sl, _) => Box::new(StraightLine::with_default_step(model)),
    };
    let obstacles = world.obstacles.clone();
    let monitor = Box::new(move |s: &StepRecord| check_state(model, sys, &obstacles, &s.q, &s.qd, &s.qdd, &s.u).map(|k| k.name().to_string()));
    let mut sim = Simulator::new(RobustController::new(model, *bounds), sys.params.clone(), world.start.clone(), opts.dt, monitor);
    sim.record = opts.record_trajectory;
    sim.integrator = opts.integrator;
    let rec = run_trial(&planner, &world.start, &world.goal, hlp.as_mut(), &mut sim, &opts.trial)?;
    let times: Vec<f64> = rec.certificates.iter().map(|c| c.timings.total).collect();
    let summary = TrialSummary {
        format: SUMMARY_FORMAT.into(),
        method: spec.name(),
        hlp: spec.hlp,
        trial,
        seed: world.seed,
        world: world.clone(),
        outcome: match rec.outcome {
            Outcome::Goal => "goal",
            Outcome::SafeStop => "safe_stop",
            Outcome::Violation => "violation",
        }
        .into(),
        violation: rec.violation.map(|(kind, time)| Violation { kind, time }),
        stop_reason: rec.stop_reason,
        iterations: rec.certificates.len(),
        brakes: rec.certificates.iter().filter(|c| c.k.is_none()).count(),
        planning_time: TimeStats::of(&times),
        overruns: times.iter().filter(|&&t| t > t_p).count(),
        planning_times: times,
        sim_time: sim.t,
        worst_tracking_ratio: sim.worst_tracking_ratio,
        true_parameters: sys.summary(model),
        wall_time: t0.elapsed().as_secs_f64(),
        simulation_wall_time: Some(sim.wall_time),
        simulation: Some(opts.simulation()),
    };
    Ok(TrialOutput { summary, certificates: rec.certificates, trajectory: std::mem::take(&mut sim.records) })
}
