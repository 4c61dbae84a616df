//! The simulator as the planner's executor: the true system (sampled
//! parameters) tracks each plan segment under the robust controller, stepped
//! by a Runge–Kutta method at a fixed rate, and every step's state is checked by a monitor.
//! The integration step and the convergence test are in
//! `tests/simulator.rs` (`simulator_integrators_converge_far_below_the_tracking_bound`).

use super::closed_loop::{track_segment, ExactChain, Integrator, SegmentStop, StepRecord};
use crate::control::RobustController;
use crate::interval::Interval;
use crate::model::BodyParams;
use crate::planner::Executor;
use crate::spatial::Float;
use crate::trajectory::{ExactPlan, Plan};

/// A check of one simulated step: `Some(kind)` is a violation.
pub type Monitor<'m> = Box<dyn FnMut(&StepRecord) -> Option<String> + 'm>;

/// The closed-loop true system.
pub struct Simulator<'a, 'm> {
    pub ctrl: RobustController<'a>,
    pub params: Vec<BodyParams<Float>>,
    /// Integration (and control) step (s).
    pub dt: f64,
    /// The Runge–Kutta method of each step (default: midpoint).
    pub integrator: Integrator,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    /// Global time (s).
    pub t: f64,
    pub monitor: Monitor<'m>,
    /// Keep every step's record (for `trajectory.json`).
    pub record: bool,
    pub records: Vec<StepRecord>,
    /// Largest `|e_j| / ε_p` seen (a tracking-bound check the planner relies on).
    pub worst_tracking_ratio: f64,
    /// Wall-clock time spent simulating (s), over every `execute`.
    pub wall_time: f64,
    /// The exact chain of the plans executed so far, and its jumps' bound.
    pub chain: ExactChain,
    /// The plan last executed and the plan-local time it was left at.
    last: Option<(ExactPlan, Interval)>,
}

impl<'a, 'm> Simulator<'a, 'm> {
    /// Starts at rest at `q0` (on the first plan's desired state).
    pub fn new(ctrl: RobustController<'a>, params: Vec<BodyParams<Float>>, q0: Vec<f64>, dt: f64, monitor: Monitor<'m>) -> Self {
        let n = q0.len();
        Simulator { ctrl, params, dt, integrator: Integrator::default(), q: q0, qd: vec![0.0; n], t: 0.0, monitor, record: false, records: Vec::new(), worst_tracking_ratio: 0.0, wall_time: 0.0, chain: ExactChain::default(), last: None }
    }
}

impl Executor for Simulator<'_, '_> {
    fn execute(&mut self, plan: &Plan, from: f64, to: f64) -> Result<(), (String, f64)> {
        let started = std::time::Instant::now();
        let result = self.execute_steps(plan, from, to);
        self.wall_time += started.elapsed().as_secs_f64();
        result
    }
}

impl Simulator<'_, '_> {
    fn execute_steps(&mut self, plan: &Plan, from: f64, to: f64) -> Result<(), (String, f64)> {
        let steps = ((to - from) / self.dt).round() as usize;
        let eps_p = self.ctrl.bounds.eps_p;
        let Simulator { ctrl, params, dt, integrator, q, qd, t, monitor, record, records, worst_tracking_ratio, chain, last, .. } = self;
        let tracked = track_segment(ctrl, params, *integrator, chain, last, plan, from, steps, *dt, q, qd, |rec| {
            let global = StepRecord { t: *t, ..rec };
            let ratio = global.q.iter().zip(&global.q_des).map(|(a, b)| (a - b).abs() / eps_p).fold(0.0, f64::max);
            *worst_tracking_ratio = worst_tracking_ratio.max(ratio);
            if let Some(kind) = monitor(&global) {
                return Err((kind, *t));
            }
            if *record {
                records.push(global);
            }
            *t += *dt;
            Ok(())
        });
        tracked.map_err(|stop| match stop {
            SegmentStop::Sim(e) => (format!("simulation: {}", e.message()), self.t),
            SegmentStop::Step(violation) => violation,
        })
    }
}
