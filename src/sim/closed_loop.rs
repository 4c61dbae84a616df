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
use crate::trajectory::Plan;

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
/// rounding premise checked at the step's start. Returns the record of the
/// step's start state and advances `q`, `q̇` in place.
///
/// # Errors
/// `Domain` if the mass matrix is not positive definite at some stage, or the
/// float nominal torque leaves its rounding allowance.
#[allow(clippy::too_many_arguments)]
pub fn integrate_step(
    method: Integrator,
    ctrl: &RobustController<'_>,
    true_params: &[BodyParams<Float>],
    desired: &dyn Fn(f64) -> (Vec<f64>, Vec<f64>, Vec<f64>),
    t: f64,
    dt: f64,
    q: &mut [f64],
    qd: &mut [f64],
) -> Result<StepRecord> {
    let model = ctrl.model;
    let n = model.dof();
    let deriv = |t: f64, q: &[f64], qd: &[f64], check: bool| -> Result<(Vec<f64>, crate::control::ControlOutput)> {
        let (qs, qds, qdds) = desired(t);
        let c = ctrl.control_with(q, qd, &qs, &qds, &qdds, check);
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
    let t_end = t_p * (plans.len() - 1) as f64 + plans.last().expect("at least one plan").t_f;
    let (mut q, mut qd, _) = chain_desired(plans, t_p, 0.0);
    let desired = |t: f64| chain_desired(plans, t_p, t);
    let steps = (t_end / dt).round() as usize;
    for s in 0..steps {
        let rec = integrate_step(Integrator::Rk4, ctrl, true_params, &desired, s as f64 * dt, dt, &mut q, &mut qd)?;
        observe(&rec);
    }
    Ok(())
}
