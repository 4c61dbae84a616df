//! Closed-loop simulation of the true system: the robust controller tracking
//! a chain of plans (each executed for `t_p`, the last one to its end, as
//! the receding-horizon loop chains them), integrated by an explicit
//! Runge–Kutta method ([`Integrator`]) with the controller evaluated at every
//! stage (continuous feedback).

use crate::control::RobustController;
use crate::dynamics::forward_dynamics;
use crate::error::Result;
use crate::model::BodyParams;
use crate::spatial::Float;
use crate::control::TrackingBounds;
use crate::interval::round::{add_up, mul_up, sqrt_up};
use crate::interval::Interval;
use crate::trajectory::{ExactPlan, Plan, PlanEnclosure};

/// One integration step's record.
#[derive(Clone, Debug)]
pub struct StepRecord {
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    /// Actual acceleration at the start of the step.
    pub qdd: Vec<f64>,
    pub q_des: Vec<f64>,
    pub qd_des: Vec<f64>,
    pub qdd_des: Vec<f64>,
    pub u: Vec<f64>,
    /// `‖ρ‖` bound the controller computed at this state.
    pub rho_norm: f64,
    pub lambda: f64,
}

/// Desired state of the chain at global time `t`.
pub fn chain_desired(plans: &[Plan], t_p: f64, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let i = ((t / t_p).floor() as usize).min(plans.len() - 1);
    plans[i].eval(t - i as f64 * t_p)
}

/// The exact chain of plans the simulated controller tracks: per plan, the
/// exact polynomial (which the reachable sets enclose), started at the
/// previous plan's float `Plan::eval(t_p)`, so it jumps by a few ulps at each
/// switch. The simulator checks the controller's premises against
/// enclosures of it ([`ExactChain::at`]) and bounds what its jumps add to
/// `V` above the checked level (`proofs/control_tracking.md`, "The float
/// plan").
#[derive(Clone, Debug, Default)]
pub struct ExactChain {
    /// Upper bound of `V − V_L` from the jumps so far (decay ignored).
    pub excess: f64,
    /// Upper bound of the jumps of every position error so far, summed
    /// (`Σ ‖δ_q‖_∞`, decay ignored).
    pub position_jumps: f64,
    /// Largest jump seen, `max ‖δ_q̇‖ + K_r ‖δ_q‖` (for reports and tests).
    pub worst_jump: f64,
    /// Number of switches bounded.
    pub switches: usize,
}

impl ExactChain {
    /// Enclosures of `plan`'s exact desired signals at the plan-local time
    /// `from + steps · dt`, the sum and product taken exactly (enclosed).
    pub fn at(plan: &ExactPlan, from: f64, steps: usize, dt: f64) -> PlanEnclosure {
        plan.at(Self::local_time(from, steps, dt))
    }

    /// An enclosure of the exact time `from + steps · dt`.
    pub fn local_time(from: f64, steps: usize, dt: f64) -> Interval {
        Interval::point(from) + Interval::point(steps as f64) * Interval::point(dt)
    }

    /// A switch from `before` (at its plan-local time `end`) to `after` (at
    /// `start`): bounds the exact chain's jump there and what it adds to `V`.
    ///
    /// # Errors
    /// `Domain` if the accumulated bound leaves the room between the checked
    /// level and the level `eps` rests on.
    pub fn switch(&mut self, bounds: &TrackingBounds, before: &ExactPlan, end: Interval, after: &ExactPlan, start: Interval) -> Result<()> {
        let (b, a) = (before.at(end), after.at(start));
        let norm = |x: &[Interval], y: &[Interval]| sqrt_up(x.iter().zip(y).fold(0.0, |acc, (&u, &v)| add_up(acc, (u - v).mag().powi(2).next_up())));
        let (dq, dqd) = (norm(&a.q, &b.q), norm(&a.qd, &b.qd));
        let dq_max = a.q.iter().zip(&b.q).map(|(&u, &v)| (u - v).mag()).fold(0.0, f64::max);
        self.worst_jump = self.worst_jump.max(add_up(dqd, mul_up(bounds.gains.k_r, dq)));
        self.excess = bounds.level_after_switch(self.excess, dq, dqd);
        self.position_jumps = add_up(self.position_jumps, dq_max);
        self.switches += 1;
        let (v_room, q_room) = bounds.switch_room();
        if self.excess <= v_room && self.position_jumps <= q_room {
            Ok(())
        } else {
            Err(crate::Error::domain(format!(
                "switch {}: the exact chain's jumps may lift V by {:.3e} above the checked level (room {v_room:.3e}) and the position errors by {:.3e} (room {q_room:.3e})",
                self.switches, self.excess, self.position_jumps
            )))
        }
    }
}

/// The explicit Runge–Kutta method of a simulation step. Both evaluate the
/// controller at every stage; the step's start is what the monitor sees.
///
/// Measured against a 0.125 ms RK4 reference over a 2 s plan started off the
/// plan (`tests/simulator.rs`): at 1 ms, RK4 is within 4e-13 rad and the
/// midpoint rule within 1.1e-8 rad and 2.2e-8 rad/s, a millionth of the
/// tracking bounds `ε_p ≈ 1e-2`, `ε_v ≈ 1e-1` that the simulation checks, at
/// half of RK4's four controller and dynamics evaluations per step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta: four stages.
    Rk4,
    /// Explicit midpoint rule (second order): two stages.
    #[default]
    Midpoint,
}

impl Integrator {
    /// The name used on the command line and in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::Midpoint => "midpoint",
        }
    }

    /// Parses [`Integrator::name`].
    ///
    /// # Errors
    /// `Input` naming the option for any other text.
    pub fn parse(text: &str, option: &str) -> Result<Integrator> {
        match text {
            "rk4" => Ok(Integrator::Rk4),
            "midpoint" => Ok(Integrator::Midpoint),
            _ => Err(crate::Error::input(format!("{option}: '{text}' must be rk4 or midpoint"))),
        }
    }
}

/// One step of the closed loop by `method` from `(q, q̇)` at time `t`, with
/// the controller evaluated at every stage (continuous feedback) and its
/// premises checked at the step's start, for the exact desired signals
/// `exact_start` encloses at `t` (`None`: the float `desired(t)` are exact).
/// Returns the record of the step's start state and advances `q`, `q̇` in
/// place.
///
/// # Errors
/// `Domain` if the mass matrix is not positive definite at some stage, or a
/// checked premise of the controller fails at the step's start.
#[allow(clippy::too_many_arguments)]
pub fn integrate_step(
    method: Integrator,
    ctrl: &RobustController<'_>,
    true_params: &[BodyParams<Float>],
    desired: &dyn Fn(f64) -> (Vec<f64>, Vec<f64>, Vec<f64>),
    exact_start: Option<&PlanEnclosure>,
    t: f64,
    dt: f64,
    q: &mut [f64],
    qd: &mut [f64],
) -> Result<StepRecord> {
    let model = ctrl.model;
    let n = model.dof();
    let deriv = |t: f64, q: &[f64], qd: &[f64], check: bool| -> Result<(Vec<f64>, crate::control::ControlOutput)> {
        let (qs, qds, qdds) = desired(t);
        let c = match (check, exact_start) {
            (true, Some(x)) => ctrl.control_against(q, qd, &qs, &qds, &qdds, x),
            _ => ctrl.control_with(q, qd, &qs, &qds, &qdds, check),
        };
        if !c.rounding_ok {
            return Err(crate::Error::domain(format!("t = {t}: float nominal torque outside its rounding allowance")));
        }
        if !c.decrease_ok {
            return Err(crate::Error::domain(format!("t = {t}: the applied input misses the Lyapunov decrease condition or the robust input's bound")));
        }
        Ok((forward_dynamics(model, true_params, q, qd, &c.u)?, c))
    };
    let (a1, c1) = deriv(t, q, qd, true)?;
    let (qs, qds, qdds) = desired(t);
    let rec = StepRecord { t, q: q.to_vec(), qd: qd.to_vec(), qdd: a1.clone(), q_des: qs, qd_des: qds, qdd_des: qdds, u: c1.u.clone(), rho_norm: c1.rho_norm, lambda: c1.lambda };
    let add = |x: &[f64], y: &[f64], h: f64| -> Vec<f64> { (0..n).map(|i| x[i] + h * y[i]).collect() };
    let (q2, v2) = (add(q, qd, dt / 2.0), add(qd, &a1, dt / 2.0));
    let (a2, _) = deriv(t + dt / 2.0, &q2, &v2, false)?;
    match method {
        Integrator::Midpoint => {
            for i in 0..n {
                q[i] += dt * v2[i];
                qd[i] += dt * a2[i];
            }
        }
        Integrator::Rk4 => {
            let (q3, v3) = (add(q, &v2, dt / 2.0), add(qd, &a2, dt / 2.0));
            let (a3, _) = deriv(t + dt / 2.0, &q3, &v3, false)?;
            let (q4, v4) = (add(q, &v3, dt), add(qd, &a3, dt));
            let (a4, _) = deriv(t + dt, &q4, &v4, false)?;
            for i in 0..n {
                q[i] += dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
    }
    Ok(rec)
}

/// Where a tracked segment stopped early: the simulation failed (a switch
/// of the exact chain or a step), or the caller's step check stopped it.
#[derive(Debug)]
pub(crate) enum SegmentStop<E> {
    Sim(crate::Error),
    Step(E),
}

/// One segment of an executed chain: `plan` tracked from its local time
/// `from` for `steps` steps of `dt` with `integrator`, each step's desired
/// state enclosed exactly ([`ExactChain::at`]) and its record (local time)
/// handed to `on_step`. Every segment after the first is a switch of the
/// exact `chain`, even a continuation of the same plan: its local times
/// restart at the float `from`, not at the exact time the last segment
/// reached. `last` holds the plan last tracked and the local time it was
/// left at; it is taken, and set again only when the segment completes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn track_segment<E>(
    ctrl: &RobustController<'_>,
    true_params: &[BodyParams<Float>],
    integrator: Integrator,
    chain: &mut ExactChain,
    last: &mut Option<(ExactPlan, Interval)>,
    plan: &Plan,
    from: f64,
    steps: usize,
    dt: f64,
    q: &mut [f64],
    qd: &mut [f64],
    mut on_step: impl FnMut(StepRecord) -> std::result::Result<(), E>,
) -> std::result::Result<(), SegmentStop<E>> {
    let exact_plan = ExactPlan::new(plan);
    if let Some((prev, end)) = last.take() {
        chain.switch(&ctrl.bounds, &prev, end, &exact_plan, Interval::point(from)).map_err(SegmentStop::Sim)?;
    }
    let desired = |t: f64| plan.eval(t);
    for s in 0..steps {
        let exact = ExactChain::at(&exact_plan, from, s, dt);
        let rec = integrate_step(integrator, ctrl, true_params, &desired, Some(&exact), from + s as f64 * dt, dt, q, qd).map_err(SegmentStop::Sim)?;
        on_step(rec).map_err(SegmentStop::Step)?;
    }
    *last = Some((exact_plan, ExactChain::local_time(from, steps, dt)));
    Ok(())
}

/// Simulate by RK4 from the chain's initial desired state (on the plan)
/// until the last plan ends; `observe` sees every step.
///
/// # Errors
/// `Domain` if the mass matrix is not positive definite at some state.
pub fn simulate_chain(
    ctrl: &RobustController<'_>,
    true_params: &[BodyParams<Float>],
    plans: &[Plan],
    t_p: f64,
    dt: f64,
    mut observe: impl FnMut(&StepRecord),
) -> Result<()> {
    let mut chain = ExactChain::default();
    let (mut q, mut qd, _) = plans[0].eval(0.0);
    let mut global = 0usize;
    let mut left: Option<(ExactPlan, Interval)> = None;
    for (i, plan) in plans.iter().enumerate() {
        // Plan i is tracked for t_p (the last one to its end) from local time 0.
        let span = if i + 1 < plans.len() { t_p } else { plan.t_f };
        let steps = (span / dt).round() as usize;
        let observed = track_segment(ctrl, true_params, Integrator::Rk4, &mut chain, &mut left, plan, 0.0, steps, dt, &mut q, &mut qd, |rec| {
            observe(&StepRecord { t: global as f64 * dt, ..rec });
            global += 1;
            Ok::<(), std::convert::Infallible>(())
        });
        match observed {
            Ok(()) => {}
            Err(SegmentStop::Sim(e)) => return Err(e),
            Err(SegmentStop::Step(never)) => match never {},
        }
    }
    Ok(())
}
