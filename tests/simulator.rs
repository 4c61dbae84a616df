//! The closed-loop simulator: RK4 and the midpoint rule at the default 1 ms
//! step converge (their errors against a 0.125 ms RK4 reference are far below
//! the tracking bounds they are checked against), and the stepping executor
//! reproduces `simulate_chain`.

use waitr::control::{Gains, RobustController, TrackingBounds};
use waitr::dynamics::{eigen_bounds_cached, EigenBoundOptions};
use waitr::model::builtin;
use waitr::planner::Executor;
use waitr::sim::{simulate_chain, Integrator, Simulator};
use waitr::trajectory::{DesiredState, Plan, PlanSettings};

fn setup() -> (waitr::model::Model, TrackingBounds) {
    let model = builtin();
    let (eig, _) = eigen_bounds_cached(&model, None, &EigenBoundOptions::default()).unwrap();
    let tb = TrackingBounds::new(Gains::default(), eig.sigma_m, eig.sigma_max).unwrap();
    (model, tb)
}

/// Final state of one plan from a start off the plan (so the controller works).
fn run(model: &waitr::model::Model, tb: TrackingBounds, dt: f64, integrator: Integrator) -> (Vec<f64>, Vec<f64>) {
    let start = DesiredState { q: vec![0.1, -0.5, 0.2, -1.5, 0.1, 0.5, 0.0], qd: vec![0.05, -0.03, 0.04, 0.02, -0.05, 0.03, 0.02], qdd: vec![0.1; 7] };
    let plan = Plan::new(start.clone(), vec![1.0, -1.0, 0.5, 1.0, -0.5, 1.0, -1.0], &PlanSettings::for_joints(7));
    let p = model.nominal_params(&waitr::spatial::Float);
    let ctrl = RobustController::new(model, tb);
    let mut q0 = start.q.clone();
    q0[1] += 0.5 * tb.eps_p;
    let mut sim = Simulator::new(ctrl, p, q0, dt, Box::new(|_| None));
    sim.integrator = integrator;
    sim.qd = start.qd.clone();
    sim.execute(&plan, 0.0, 2.0).unwrap();
    (sim.q, sim.qd)
}

#[test]
fn simulator_integrators_converge_far_below_the_tracking_bound() {
    let (model, tb) = setup();
    let reference = run(&model, tb, 1.25e-4, Integrator::Rk4);
    for integrator in [Integrator::Rk4, Integrator::Midpoint] {
        let mut errors = Vec::new();
        for dt in [4e-3, 2e-3, 1e-3] {
            let (q, qd) = run(&model, tb, dt, integrator);
            let eq = q.iter().zip(&reference.0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            let ev = qd.iter().zip(&reference.1).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!("{} dt {dt}: |q − q_ref| {eq:.2e}, |q̇ − q̇_ref| {ev:.2e}", integrator.name());
            errors.push((eq, ev));
        }
        let (eq, ev) = errors[2];
        // The default step's error is a tiny fraction of the bounds checked against it.
        assert!(eq < 1e-4 * tb.eps_p && ev < 1e-4 * tb.eps_v, "{integrator:?}, dt = 1 ms: {eq:e}, {ev:e}");
        // And it shrinks with the step (converging, not merely small).
        assert!(errors[0].0 > errors[2].0 && errors[0].1 > errors[2].1, "{integrator:?}: {errors:?}");
        if integrator == Integrator::Midpoint {
            // Second order: halving the step divides the error by about 4.
            for w in errors.windows(2) {
                assert!(w[0].0 > 3.0 * w[1].0 && w[0].1 > 3.0 * w[1].1, "midpoint is not second order: {errors:?}");
            }
        }
    }
}

#[test]
fn simulator_executor_matches_simulate_chain() {
    let (model, tb) = setup();
    let start = DesiredState::at_rest(vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let settings = PlanSettings::for_joints(7);
    let plan = Plan::new(start.clone(), vec![0.5; 7], &settings);
    let p = model.nominal_params(&waitr::spatial::Float);
    let mut chain = Vec::new();
    simulate_chain(&RobustController::new(&model, tb), &p, std::slice::from_ref(&plan), settings.t_p, 1e-3, |s| chain.push(s.q.clone())).unwrap();
    let mut sim = Simulator::new(RobustController::new(&model, tb), p, start.q.clone(), 1e-3, Box::new(|_| None));
    // `simulate_chain` integrates by RK4.
    sim.integrator = Integrator::Rk4;
    sim.record = true;
    sim.execute(&plan, 0.0, 1.0).unwrap();
    sim.execute(&plan, 1.0, 2.0).unwrap();
    assert_eq!(sim.records.len(), chain.len());
    let worst = sim.records.iter().zip(&chain).map(|(r, q)| r.q.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
    assert!(worst < 1e-12, "executor and chain differ by {worst}");
    // A monitor that reports a violation stops the execution at that step.
    let mut sim = Simulator::new(RobustController::new(&model, tb), model.nominal_params(&waitr::spatial::Float), start.q, 1e-3, Box::new(|s| (s.t >= 0.5).then(|| "test".to_string())));
    let err = sim.execute(&plan, 0.0, 1.0).unwrap_err();
    assert_eq!(err.0, "test");
    assert!((err.1 - 0.5).abs() < 1.5e-3, "stopped at {}", err.1);
}

/// The exact chain's switches (`proofs/control_tracking.md`, "The float
/// plan"): along a receding-horizon chain of plans, each started at the
/// previous plan's float `Plan::eval(t_p)`, the executor bounds every jump
/// of the exact chain, and the bounds stay inside the room
/// `TrackingBounds::switch_room` leaves. The jumps are real (a few ulps,
/// not zero) and the check can fail: a plan started 10⁻⁵ rad off the
/// previous one stops the simulation at the switch.
#[test]
fn simulator_exact_chain_bounds_every_switch_within_its_room() {
    let (model, tb) = setup();
    let settings = PlanSettings::for_joints(7);
    let p = model.nominal_params(&waitr::spatial::Float);
    let mut start = DesiredState::at_rest(vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let mut sim = Simulator::new(RobustController::new(&model, tb), p.clone(), start.q.clone(), 1e-3, Box::new(|_| None));
    let ks = [[0.5, -0.3, 0.2, 0.4, -0.6, 0.3, 0.1], [-0.2, 0.4, -0.5, 0.1, 0.3, -0.4, 0.6], [0.3, 0.3, -0.3, -0.3, 0.2, 0.2, -0.2], [0.0, -0.5, 0.5, 0.0, -0.1, 0.1, 0.4]];
    let mut last = None;
    for k in ks {
        let plan = Plan::new(start.clone(), k.to_vec(), &settings);
        sim.execute(&plan, 0.0, settings.t_p).unwrap();
        let (q, qd, qdd) = plan.eval(settings.t_p);
        start = DesiredState { q, qd, qdd };
        last = Some(plan);
    }
    // Brake on the last plan: a continuation, bounded like a switch.
    let last = last.unwrap();
    sim.execute(&last, settings.t_p, last.t_f).unwrap();
    let (v_room, q_room) = tb.switch_room();
    let c = &sim.chain;
    eprintln!("exact chain: {} switches, worst jump {:.2e}, V excess {:.2e} of {v_room:.2e}, position jumps {:.2e} of {q_room:.2e}", c.switches, c.worst_jump, c.excess, c.position_jumps);
    assert_eq!(c.switches, 4);
    assert!(c.worst_jump > 0.0 && c.excess > 0.0, "no jump was bounded");
    assert!(c.excess < 1e-4 * v_room && c.position_jumps < 1e-4 * q_room, "the jumps use more room than expected");
    // A start off the previous plan's end by 1e-5 rad: far beyond the room.
    let mut off = start.clone();
    off.q[2] += 1e-5;
    let mut sim2 = Simulator::new(RobustController::new(&model, tb), p, last.start.q.clone(), 1e-3, Box::new(|_| None));
    sim2.qd = last.start.qd.clone();
    let b = Plan::new(off, vec![0.0; 7], &settings);
    sim2.execute(&last, 0.0, settings.t_p).unwrap();
    let err = sim2.execute(&b, 0.0, settings.t_p).unwrap_err();
    assert!(err.0.contains("jumps"), "unexpected error {}", err.0);
}
