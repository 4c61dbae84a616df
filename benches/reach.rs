//! One planning iteration's reachable sets and contact constraints on the
//! built-in model (128 intervals, 7 joints + object). Results: `reports/bench/reach.md`.

// The binary's allocator (`src/main.rs`): the benchmarks time what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[path = "common/obstacles.rs"]
mod obstacles;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use waitr::constraints::ContactConstraint;
use waitr::control::{Gains, TrackingBounds};
use waitr::model::builtin;
use waitr::planner::{Method, Planner, PlannerSettings};
use waitr::reach::{reach_iteration, ReachSettings};
use waitr::trajectory::DesiredState;

fn collision(c: &mut Criterion) {
    use waitr::constraints::CollisionConstraint;
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let start = DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.2; 7], qdd: vec![0.3; 7] };
    let mut with_occ = ReachSettings::for_model(&model);
    with_occ.input = false;
    let mut without = with_occ.clone();
    without.occupancy_generators = 0;
    c.bench_function("reach: wrench only (no occupancy), 128 intervals", |b| b.iter(|| reach_iteration(&model, black_box(&start), &without, &tb).unwrap()));
    c.bench_function("reach: wrench + occupancy of 11 boxes, 128 intervals", |b| b.iter(|| reach_iteration(&model, black_box(&start), &with_occ, &tb).unwrap()));
    // The occupancy on its own (as the ARMOUR baseline computes it): joint
    // states, rotations, the mismatch and Coriolis bounds and the swept boxes.
    let occ_only = ReachSettings { wrench: false, ..with_occ.clone() };
    c.bench_function("reach: occupancy of 11 boxes without the wrench, 128 intervals", |b| b.iter(|| reach_iteration(&model, black_box(&start), &occ_only, &tb).unwrap()));
    // Issue 6's sets: the forward occupancy alone (joint positions with
    // their tracking error, rotations, pose chains, swept boxes), the same
    // floats as the row above's occupancy, without its mismatch and
    // Coriolis bounds.
    c.bench_function("reach: forward occupancy alone of 11 boxes, 128 intervals", |b| b.iter(|| waitr::reach::forward_occupancy(&model, black_box(&start), &occ_only, &tb, None).unwrap()));
    let r = reach_iteration(&model, &start, &with_occ, &tb).unwrap();
    // 10 obstacles close to the arm: 0.15 m beside the swept boxes' centres.
    let centres: Vec<[f64; 3]> = r.intervals[64].occupancy.iter().map(|o| o.center_at(&[0.0; 7])).collect();
    let obstacles = obstacles::beside(&centres);
    c.bench_function("reach: wrench + occupancy of the boxes the screen keeps near these 10 obstacles, 128 intervals", |b| {
        b.iter(|| waitr::reach::reach_iteration_among(&model, black_box(&start), &with_occ, &tb, &obstacles).unwrap())
    });
    // As ARMOUR's planner forms them among these obstacles: the joint-state
    // sets, the occupancy of the boxes the screen keeps, and the constraints.
    c.bench_function("reach: occupancy of the boxes the screen keeps near these 10 obstacles, without the wrench, and their collision constraints", |b| {
        b.iter(|| {
            let r = waitr::reach::reach_iteration_among(&model, black_box(&start), &occ_only, &tb, &obstacles).unwrap();
            waitr::constraints::CollisionSet::new(r.intervals.iter().flat_map(|iv| iv.occupancy.iter()), &obstacles).len()
        })
    });
    c.bench_function("reach: forward occupancy alone of the boxes the screen keeps near these 10 obstacles", |b| {
        b.iter(|| waitr::reach::forward_occupancy(&model, black_box(&start), &occ_only, &tb, Some(&obstacles)).unwrap())
    });
    let screened = waitr::reach::forward_occupancy(&model, &start, &occ_only, &tb, Some(&obstacles)).unwrap();
    c.bench_function("collision set: build from that occupancy, 10 obstacles", |b| b.iter(|| waitr::constraints::CollisionSet::new(black_box(&screened).iter().flatten(), &obstacles).len()));
    c.bench_function("reach: forward occupancy alone of the boxes the screen keeps near these 10 obstacles, and their collision constraints", |b| {
        b.iter(|| {
            let occ = waitr::reach::forward_occupancy(&model, black_box(&start), &occ_only, &tb, Some(&obstacles)).unwrap();
            waitr::constraints::CollisionSet::new(occ.iter().flatten(), &obstacles).len()
        })
    });
    c.bench_function("collision constraints: build for 10 obstacles x 11 boxes x 128 intervals", |b| {
        b.iter(|| r.intervals.iter().flat_map(|iv| iv.occupancy.iter().flat_map(|o| obstacles.iter().filter_map(move |ob| CollisionConstraint::relevant(o, ob)))).count())
    });
    let cons: Vec<CollisionConstraint> = r.intervals.iter().flat_map(|iv| iv.occupancy.iter().flat_map(|o| obstacles.iter().filter_map(move |ob| CollisionConstraint::relevant(o, ob)))).collect();
    eprintln!("collision constraints kept after pruning: {} of {} ({} facets)", cons.len(), 10 * 11 * 128, cons.iter().map(|c| c.facet_count()).sum::<usize>());
    let k = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7];
    let set = waitr::constraints::CollisionSet::new(r.intervals.iter().flat_map(|iv| iv.occupancy.iter()), &obstacles);
    let work = set.eval_max_counted(&k, &mut [0.0; 7]).1;
    eprintln!("collision set at k: {} of {} centres summed, {} of {} constraints scanned", work.centres, set.groups().len(), work.scanned, set.len());
    c.bench_function("collision set: max over all kept constraints + subgradient at one k", |b| {
        b.iter(|| {
            let mut g = vec![0.0; 7];
            set.eval_max(black_box(&k), &mut g)
        })
    });
    c.bench_function("collision constraints: all kept, value + subgradient at one k", |b| {
        b.iter(|| {
            let mut g = vec![0.0; 7];
            cons.iter().map(|c| c.eval(black_box(&k), &mut g)).fold(f64::MIN, f64::max)
        })
    });
}

fn reach(c: &mut Criterion) {
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let start = DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.2; 7], qdd: vec![0.3; 7] };
    // The defaults sweep the collision boxes too; these rows leave them out
    // (the `collision` group times them).
    let mut wrench_only = ReachSettings::for_model(&model);
    wrench_only.input = false;
    wrench_only.occupancy_generators = 0;
    c.bench_function("reach: contact wrench, 128 intervals (cap 200)", |b| b.iter(|| reach_iteration(&model, black_box(&start), &wrench_only, &tb).unwrap()));
    let full = ReachSettings { input: true, ..wrench_only.clone() };
    c.bench_function("reach: contact wrench + nominal input, 128 intervals", |b| b.iter(|| reach_iteration(&model, black_box(&start), &full, &tb).unwrap()));
    let mut small = wrench_only.clone();
    small.reduce.max_monomials = 48;
    c.bench_function("reach: contact wrench, 128 intervals (cap 48)", |b| b.iter(|| reach_iteration(&model, black_box(&start), &small, &tb).unwrap()));
    // As a WAITR planning iteration forms them: the wrench per 16 intervals
    // first (until a group of 16 settles no group of 4) and per 4 only where
    // a contact row could become active, with the contact constraints; and,
    // in the same run, the fine sets everywhere.
    let mut ps = PlannerSettings::for_model(&model, Method::Waitr);
    ps.reach = wrench_only.clone();
    let coarse_first = Planner::new(&model, tb, ps.clone(), vec![]);
    // Issue 5's whole scope: the input enclosure (for the torque rows) too.
    let with_input = Planner::new(&model, tb, PlannerSettings { reach: full.clone(), ..ps.clone() }, vec![]);
    let fine = Planner::new(&model, tb, PlannerSettings { coarse_wrench_split: 0, ..ps }, vec![]);
    let kept = coarse_first.reach_and_contact(&start).unwrap().coarse_kept.iter().filter(|&&k| k).count();
    eprintln!("coarse first: {kept} of 128 intervals keep the coarse wrench at this start");
    c.bench_function("reach: contact wrench and contact constraints as the planner forms them (coarse first), 128 intervals", |b| b.iter(|| coarse_first.reach_and_contact(black_box(&start)).unwrap()));
    c.bench_function("reach: contact wrench and contact constraints, the fine sets everywhere, 128 intervals", |b| b.iter(|| fine.reach_and_contact(black_box(&start)).unwrap()));
    c.bench_function("reach: contact wrench, nominal input and contact constraints as the planner forms them, 128 intervals", |b| b.iter(|| with_input.reach_and_contact(black_box(&start)).unwrap()));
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
    targets = reach, collision
}
criterion_main!(benches);
