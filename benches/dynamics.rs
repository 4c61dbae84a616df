//! Criterion benchmarks of the float and interval dynamics on the built-in
//! 7-DOF model, and of one step of the closed-loop simulation built on them
//! (the experiment's simulator). Results: `reports/bench/dynamics.md`.

// The binary's allocator (`src/main.rs`): the benchmarks time what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use waitr::dynamics::{crba, forward_dynamics, rnea, RneaInput};
use waitr::interval::Interval;
use waitr::model::builtin;
use waitr::spatial::{Float, Intervals};

fn dynamics(c: &mut Criterion) {
    let model = builtin();
    let p = model.nominal_params(&Float);
    let q = [0.3, -0.7, 1.1, -1.9, 0.5, 1.2, -0.4];
    let qd = [0.5, -0.4, 0.3, 0.6, -0.8, 0.7, -0.2];
    let qdd = [1.0, -0.5, 0.8, -1.2, 2.0, -1.5, 0.6];
    c.bench_function("float rnea (7 dof + object)", |b| {
        b.iter(|| rnea(&Float, &model, &p, &RneaInput { q: black_box(&q), qd: &qd, qd_aux: None, qdd: &qdd, gravity: true }))
    });
    c.bench_function("float crba (7 dof + object)", |b| b.iter(|| crba(&Float, &model, &p, black_box(&q))));
    let tau = rnea(&Float, &model, &p, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true }).tau;
    c.bench_function("float forward dynamics (crba + rnea + cholesky)", |b| b.iter(|| forward_dynamics(&model, &p, black_box(&q), &qd, &tau)));
    let ip = model.interval_params(&Intervals);
    let iq: Vec<Interval> = q.iter().map(|&x| Interval::centered(x, 0.01)).collect();
    let iqd: Vec<Interval> = qd.iter().map(|&x| Interval::centered(x, 0.05)).collect();
    let iqdd: Vec<Interval> = qdd.iter().map(|&x| Interval::centered(x, 0.1)).collect();
    c.bench_function("interval rnea (±3% parameters)", |b| {
        b.iter(|| rnea(&Intervals, &model, &ip, &RneaInput { q: black_box(&iq), qd: &iqd, qd_aux: None, qdd: &iqdd, gravity: true }))
    });
    c.bench_function("interval crba (±3% parameters)", |b| b.iter(|| crba(&Intervals, &model, &ip, black_box(&iq))));
}

/// The simulator's step: the robust controller (its interval mismatch bound,
/// with and without the rounding check the step's start makes), one step of
/// the closed loop by RK4 and by the midpoint rule (the controller at every
/// stage, forward dynamics of the true system), and the monitor's check of
/// one state.
fn closed_loop(c: &mut Criterion) {
    use rand::SeedableRng;
    use waitr::control::{Gains, RobustController, TrackingBounds};
    use waitr::sim::{check_state, integrate_step, sample_true_system, ExactChain, Integrator};
    use waitr::trajectory::{DesiredState, ExactPlan, Plan, PlanSettings};
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let ctrl = RobustController::new(&model, tb);
    let sys = sample_true_system(&model, &mut rand_chacha::ChaCha8Rng::seed_from_u64(3), false);
    let start = DesiredState { q: vec![0.3, -0.7, 1.1, -1.9, 0.5, 1.2, -0.4], qd: vec![0.2; 7], qdd: vec![0.3; 7] };
    let plan = Plan::new(start, vec![0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5], &PlanSettings::for_joints(7));
    // A state off the plan by a few tracking-error units, so that the robust term acts.
    let (qs, qds, qdds) = plan.eval(0.4);
    let q: Vec<f64> = qs.iter().map(|x| x + 2e-3).collect();
    let qd: Vec<f64> = qds.iter().map(|x| x - 4e-3).collect();
    c.bench_function("robust controller at a state (mismatch bound + rounding check)", |b| b.iter(|| ctrl.control(black_box(&q), &qd, &qs, &qds, &qdds)));
    c.bench_function("robust controller at a state (mismatch bound only)", |b| b.iter(|| ctrl.control_with(black_box(&q), &qd, &qs, &qds, &qdds, false)));
    let exact_plan = ExactPlan::new(&plan);
    c.bench_function("enclosure of the exact plan at a step start", |b| b.iter(|| ExactChain::at(black_box(&exact_plan), 0.4, 0, 1e-3)));
    let exact = ExactChain::at(&exact_plan, 0.4, 0, 1e-3);
    c.bench_function("robust controller at a state, checked against the exact plan's enclosure", |b| b.iter(|| ctrl.control_against(black_box(&q), &qd, &qs, &qds, &qdds, &exact)));
    let desired = |t: f64| plan.eval(t);
    for (integrator, label) in [(Integrator::Rk4, "closed-loop RK4 step, 1 ms (controller at 4 stages, true forward dynamics)"), (Integrator::Midpoint, "closed-loop midpoint step, 1 ms (controller at 2 stages, true forward dynamics)")] {
        c.bench_function(label, |b| {
            b.iter(|| {
                let (mut q, mut qd) = (q.clone(), qd.clone());
                let exact = ExactChain::at(&exact_plan, 0.4, 0, 1e-3);
                integrate_step(integrator, &ctrl, &sys.params, &desired, Some(&exact), 0.4, 1e-3, &mut q, &mut qd).unwrap()
            })
        });
    }
    let rec = integrate_step(Integrator::Rk4, &ctrl, &sys.params, &desired, Some(&exact), 0.4, 1e-3, &mut q.clone(), &mut qd.clone()).unwrap();
    c.bench_function("monitor check of one state (contact, limits; no obstacles)", |b| b.iter(|| check_state(&model, &sys, &[], black_box(&rec.q), &rec.qd, &rec.qdd, &rec.u)));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1));
    targets = dynamics, closed_loop
}
criterion_main!(benches);
