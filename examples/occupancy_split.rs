//! Measurement behind `ReachSettings::occupancy_split` (`reports/bench/reach.md`,
//! fourteenth session): the occupancy alone (no wrench, no input sets) of
//! 25 planning starts (every fourth iteration of the benchmark's first 20 in
//! the worlds of trials 0–4), per group of 1, 2, 4 and 8 intervals: time per
//! start and the generators' absolute sums over all swept boxes, against the
//! first grouping listed. Group `0` times the same sets without occupancy.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release --example occupancy_split`
//! (`SPLITS=1,0,2,4,8` chooses the groupings, `REPS=n` repeats each, `CAP=n`
//! sets the pose chain's monomial cap).
use waitr::control::TrackingBounds;
use waitr::experiment::{random_world, trial_seed, WorldSettings};
use waitr::planner::hlp::StraightLine;
use waitr::planner::{run_trial, Method, NominalExecutor, Planner, PlannerSettings, TrialSettings};
use waitr::reach::{reach_iteration_among, ReachSettings};
use waitr::trajectory::DesiredState;

fn main() {
    let model = waitr::model::builtin();
    let bounds = TrackingBounds::certified(&model).unwrap();
    let mut cases = Vec::new();
    for w in 0..5 {
        let world = random_world(&model, trial_seed(0, w), &WorldSettings::default()).unwrap();
        let mut s = PlannerSettings::for_model(&model, Method::Waitr);
        s.time_limit = Some(std::time::Duration::from_secs(60));
        let planner = Planner::new(&model, bounds, s, world.obstacles.clone());
        let settings = TrialSettings { max_iterations: 20, ..TrialSettings::default() };
        let rec = run_trial(&planner, &world.start, &world.goal, &mut StraightLine::with_default_step(&model), &mut NominalExecutor::default(), &settings).unwrap();
        for c in rec.certificates.iter().step_by(4) {
            cases.push((world.obstacles.clone(), DesiredState { q: c.start.q.clone(), qd: c.start.qd.clone(), qdd: c.start.qdd.clone() }));
        }
    }
    let splits: Vec<usize> = std::env::var("SPLITS").unwrap_or_else(|_| "1,0,2,4,8".into()).split(',').map(|x| x.trim().parse().expect("SPLITS: numbers")).collect();
    let reps: usize = std::env::var("REPS").ok().and_then(|x| x.parse().ok()).unwrap_or(1);
    let mut first: Option<Vec<f64>> = None;
    for &split in &splits {
        let mut rs = ReachSettings::for_model(&model);
        rs.wrench = false;
        rs.input = false;
        rs.occupancy_split = split.max(1);
        if let Some(cap) = std::env::var("CAP").ok().and_then(|x| x.parse().ok()) {
            rs.occupancy_reduce.max_monomials = cap;
        }
        if split == 0 {
            rs.occupancy_generators = 0;
        }
        let t0 = std::time::Instant::now();
        let mut sums = Vec::new();
        let mut boxes = 0usize;
        for (i, (obstacles, start)) in cases.iter().cycle().take(cases.len() * reps).enumerate() {
            let r = reach_iteration_among(&model, start, &rs, &bounds, obstacles).unwrap();
            let occ = r.intervals.iter().flat_map(|iv| iv.occupancy.iter());
            let sum: f64 = occ.map(|o| o.generators.iter().map(|g| g[0].abs() + g[1].abs() + g[2].abs()).sum::<f64>()).sum();
            if i < cases.len() {
                boxes += r.intervals.iter().map(|iv| iv.occupancy.len()).sum::<usize>();
                sums.push(sum);
            }
        }
        let per_start = t0.elapsed().as_secs_f64() / (cases.len() * reps) as f64;
        let total: f64 = sums.iter().sum();
        let ratio = first.as_ref().filter(|_| split > 0).map(|f| sums.iter().zip(f).map(|(a, b)| a / b).fold(0.0, f64::max));
        println!("group {split}: {:.1} ms per start, {boxes} swept boxes, generator sums {total:.3} m in all{}", 1e3 * per_start, ratio.map_or(String::new(), |r| format!(", worst start {r:.4} of the first grouping's")));
        if first.is_none() && split > 0 {
            first = Some(sums);
        }
    }
}
