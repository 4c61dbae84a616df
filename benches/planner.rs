//! One planning iteration (reachable sets, constraints, optimisation,
//! re-check, certificate) on the first standard world of `waitr bench`.
use criterion::{criterion_group, criterion_main, Criterion};
use waitr::control::TrackingBounds;
use waitr::planner::hlp::{HighLevelPlanner, StraightLine};
use waitr::planner::{Method, Planner, PlannerSettings};
use waitr::trajectory::DesiredState;

fn bench(c: &mut Criterion) {
    let model = waitr::model::builtin();
    let tb = TrackingBounds::certified(&model).unwrap();
    let world = waitr::experiment::random_world(&model, waitr::experiment::trial_seed(0, 0), &Default::default()).unwrap();
    let start = DesiredState::at_rest(world.start.clone());
    let waypoint = StraightLine::with_default_step(&model).waypoint(&start.q, &world.goal);
    for method in [Method::Waitr, Method::Armour] {
        let mut s = PlannerSettings::for_model(&model, method);
        s.time_limit = Some(std::time::Duration::from_secs(60));
        let planner = Planner::new(&model, tb, s, world.obstacles.clone());
        c.bench_function(&format!("planning iteration ({}), world 0, 10 obstacles", method.name()), |b| b.iter(|| planner.plan_iteration(0, &start, &waypoint, &[0.0; 7]).unwrap()));
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
