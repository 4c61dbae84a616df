//! The receding-horizon loop (WAITR Alg. 3). Each iteration plans from the
//! previous plan's desired state at `t_p` (Rem. 6), while the robot executes
//! the previous plan's first `t_p` seconds. If no certified `k` is found, the
//! robot keeps executing the previous plan, whose second half brakes to rest,
//! and the trial ends with a safe stop. When a certified plan comes to rest
//! within the goal tolerance, it is executed to rest and the trial ends.

use super::hlp::HighLevelPlanner;
use super::iteration::Planner;
use crate::certificate::Certificate;
use crate::error::Result;
use crate::trajectory::{DesiredState, Plan};

/// How the robot executes plans (a simulator of the true system, or the
/// nominal model following the desired motion exactly).
pub trait Executor {
    /// Track `plan` over plan-local times `[from, to]`; `Err` ends the trial
    /// with the violation found (kind, global time).
    fn execute(&mut self, plan: &Plan, from: f64, to: f64) -> std::result::Result<(), (String, f64)>;
}

/// An executor that follows the desired motion exactly (no simulation).
#[derive(Default)]
pub struct NominalExecutor {
    pub time: f64,
}

impl Executor for NominalExecutor {
    fn execute(&mut self, _plan: &Plan, from: f64, to: f64) -> std::result::Result<(), (String, f64)> {
        self.time += to - from;
        Ok(())
    }
}

/// Settings of one trial.
#[derive(Clone, Debug)]
pub struct TrialSettings {
    /// Goal reached when every joint is within this of the goal (rad; wrapped
    /// for continuous joints).
    pub goal_tolerance: f64,
    /// Planning iterations before the trial gives up (and brakes to a stop).
    pub max_iterations: usize,
}

impl Default for TrialSettings {
    fn default() -> Self {
        TrialSettings { goal_tolerance: std::f64::consts::PI / 30.0, max_iterations: 100 }
    }
}

/// How a trial ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Goal,
    SafeStop,
    Violation,
}

/// The record of one trial.
#[derive(Clone, Debug)]
pub struct TrialRecord {
    pub outcome: Outcome,
    /// `(kind, time)` of the first violation.
    pub violation: Option<(String, f64)>,
    pub certificates: Vec<Certificate>,
    /// The plans executed, in order (each for `t_p`, the last to its end).
    pub plans: Vec<Plan>,
    /// Why the trial stopped when it was not the goal.
    pub stop_reason: Option<String>,
}

/// Whether `q` is within `tol` of `goal` on every joint.
pub fn at_goal(q: &[f64], goal: &[f64], continuous: &[bool], tol: f64) -> bool {
    q.iter().zip(goal).zip(continuous).all(|((a, b), &c)| {
        let d = if c { super::hlp::wrap_angle(a - b) } else { a - b };
        d.abs() <= tol
    })
}

/// Run one trial from rest at `start` toward `goal`.
///
/// # Errors
/// Planner errors (bad lengths, no object); violations are outcomes, not errors.
pub fn run_trial(planner: &Planner<'_>, start: &[f64], goal: &[f64], hlp: &mut dyn HighLevelPlanner, exec: &mut dyn Executor, settings: &TrialSettings) -> Result<TrialRecord> {
    let n = planner.model.dof();
    let continuous: Vec<bool> = planner.model.joints.iter().map(|j| j.position_limit.is_none()).collect();
    let t_p = planner.settings.reach.plan.t_p;
    let mut desired = DesiredState::at_rest(start.to_vec());
    let mut current: Option<Plan> = None;
    let mut warm = vec![0.0; n];
    let mut record = TrialRecord { outcome: Outcome::SafeStop, violation: None, certificates: Vec::new(), plans: Vec::new(), stop_reason: None };
    let violated = |record: &mut TrialRecord, v: (String, f64)| {
        record.outcome = Outcome::Violation;
        record.violation = Some(v);
    };
    for iteration in 0..settings.max_iterations {
        let waypoint = hlp.waypoint(&desired.q, goal);
        let out = planner.plan_iteration(iteration, &desired, &waypoint, &warm)?;
        record.certificates.push(out.certificate);
        let Some(plan) = out.plan else {
            // Brake: finish the previous plan (its second half brakes to rest).
            record.stop_reason = Some(match &out.rejection {
                Some(r) => format!("iteration {iteration}: no certified plan ({} bound {:.3e} in interval {})", r.family, r.upper, r.interval),
                None => format!("iteration {iteration}: no certified plan in time"),
            });
            if let Some(prev) = &current {
                if let Err(v) = exec.execute(prev, t_p, prev.t_f) {
                    violated(&mut record, v);
                }
            }
            return Ok(record);
        };
        warm = plan.k.clone();
        record.plans.push(plan.clone());
        let (q, qd, qdd) = plan.eval(t_p);
        if at_goal(&plan.eval(plan.t_f).0, goal, &continuous, settings.goal_tolerance) {
            // Close enough: execute this plan to rest and stop there.
            if let Err(v) = exec.execute(&plan, 0.0, plan.t_f) {
                violated(&mut record, v);
                return Ok(record);
            }
            record.outcome = Outcome::Goal;
            return Ok(record);
        }
        if let Err(v) = exec.execute(&plan, 0.0, t_p) {
            violated(&mut record, v);
            return Ok(record);
        }
        desired = DesiredState { q, qd, qdd };
        current = Some(plan);
    }
    record.stop_reason = Some(format!("no goal after {} iterations", settings.max_iterations));
    if let Some(prev) = &current {
        if let Err(v) = exec.execute(prev, t_p, prev.t_f) {
            violated(&mut record, v);
        }
    }
    Ok(record)
}
