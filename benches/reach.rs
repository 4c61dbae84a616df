//! One planning iteration's reachable sets and contact constraints on the
//! built-in model (128 intervals, 7 joints + object). Results: `reports/bench/reach.md`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use waitr::constraints::ContactConstraint;
use waitr::control::{Gains, TrackingBounds};
use waitr::model::builtin;
use waitr::reach::{reach_iteration, ReachSettings};
use waitr::trajectory::DesiredState;

fn reach(c: &mut Criterion) {
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let start = DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.2; 7], qdd: vec![0.3; 7] };
    let mut wrench_only = ReachSettings::for_model(&model);
    wrench_only.input = false;
    c.bench_function("reach: contact wrench, 128 intervals (cap 200)", |b| b.iter(|| reach_iteration(&model, black_box(&start), &wrench_only, &tb).unwrap()));
    let full = ReachSettings::for_model(&model);
    c.bench_function("reach: contact wrench + nominal input, 128 intervals", |b| b.iter(|| reach_iteration(&model, black_box(&start), &full, &tb).unwrap()));
    let mut small = wrench_only.clone();
    small.reduce.max_monomials = 48;
    c.bench_function("reach: contact wrench, 128 intervals (cap 48)", |b| b.iter(|| reach_iteration(&model, black_box(&start), &small, &tb).unwrap()));
    let r = reach_iteration(&model, &start, &wrench_only, &tb).unwrap();
    let cons: Vec<ContactConstraint> = r.intervals.iter().map(|i| ContactConstraint::new(i, 7, 0.6, 0.029, 0.01)).collect();
    let k = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7];
    c.bench_function("contact constraints: all 128 intervals, value + gradient at one k", |b| {
        b.iter(|| {
            let mut g = [vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]];
            cons.iter().map(|c| c.eval(black_box(&k), Some(&mut g)).slip).sum::<f64>()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(10)).warm_up_time(std::time::Duration::from_secs(2));
    targets = reach
}
criterion_main!(benches);
