//! The simulator as the planner's executor: the true system (sampled
//! parameters) tracks each plan segment under the robust controller, stepped
//! by a Runge–Kutta method at a fixed rate, and every step's state is checked by a monitor.
//! The integration step and the convergence test are in
//! `tests/simulator.rs` (`simulator_integrators_converge_far_below_the_tracking_bound`).

use super::closed_loop::{integrate_step, ExactChain, Integrator, StepRecord};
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
        let desired = |t: f64| plan.eval(t);
        let eps_p = self.ctrl.bounds.eps_p;
        // Every segment after the first is a switch of the exact chain, even
        // a continuation of the same plan: its local times restart at the
        // float `from`, not at the exact time the last segment reached.
        let exact_plan = ExactPlan::new(plan);
        if let Some((prev, end)) = self.last.take() {
            if let Err(e) = self.chain.switch(&self.ctrl.bounds, &prev, end, &exact_plan, Interval::point(from)) {
                return Err((format!("simulation: {}", e.message()), self.t));
            }
        }
        for s in 0..steps {
            let local = from + s as f64 * self.dt;
            let exact = ExactChain::at(&exact_plan, from, s, self.dt);
            let rec = match integrate_step(self.integrator, &self.ctrl, &self.params, &desired, Some(&exact), local, self.dt, &mut self.q, &mut self.qd) {
                Ok(r) => r,
                Err(e) => return Err((format!("simulation: {}", e.message()), self.t)),
            };
            let global = StepRecord { t: self.t, ..rec };
            let ratio = global.q.iter().zip(&global.q_des).map(|(a, b)| (a - b).abs() / eps_p).fold(0.0, f64::max);
            self.worst_tracking_ratio = self.worst_tracking_ratio.max(ratio);
            if let Some(kind) = (self.monitor)(&global) {
                return Err((kind, self.t));
            }
            if self.record {
                self.records.push(global);
            }
            self.t += self.dt;
        }
        self.last = Some((exact_plan, ExactChain::local_time(from, steps, self.dt)));
        Ok(())
    }
}
