//! Criterion benchmarks of the float and interval dynamics on the built-in
//! 7-DOF model. Results: `reports/bench/dynamics.md`.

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

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1));
    targets = dynamics
}
criterion_main!(benches);
