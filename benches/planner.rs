//! One planning iteration (reachable sets, constraints, optimisation,
//! re-check, certificate) on the first standard world of `waitr bench`, and
//! the optimiser's constraint evaluation there.

// The binary's allocator (`src/main.rs`): the benchmarks time what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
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
    // What the optimiser calls: every watched row at one k (values alone, as
    // for the augmented Lagrangian's F1, and values with the Jacobian), from
    // a worker of the thread pool as in the command line (`main` runs every
    // command there). `RAYON_NUM_THREADS=1` gives the one-thread times.
    let planner = Planner::new(&model, tb, PlannerSettings::for_model(&model, Method::Waitr), world.obstacles.clone());
    let problem = planner.problem(&start, &waypoint).unwrap();
    let (m, k) = (problem.constraint_count(), [0.3, -0.2, 0.5, 0.1, -0.7, 0.2, 0.9]);
    let (mut values, mut jac) = (vec![0.0; m], vec![0.0; m * 7]);
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    let mut on_pool = |iters: u64, with_jacobian: bool| {
        pool.install(|| {
            let t = std::time::Instant::now();
            for _ in 0..iters {
                problem.eval_constraints(&k, &mut values, with_jacobian.then_some(&mut jac[..]));
            }
            t.elapsed()
        })
    };
    c.bench_function(&format!("optimiser constraint values at one k ({m} rows), world 0"), |b| b.iter_custom(|iters| on_pool(iters, false)));
    c.bench_function(&format!("optimiser constraint values + Jacobian at one k ({m} rows), world 0"), |b| b.iter_custom(|iters| on_pool(iters, true)));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
