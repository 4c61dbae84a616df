//! Measurement behind `reports/bench/reach.md` ("time splitting"): the
//! contact-wrench sets over `128 / SPLIT` intervals, each split in time into
//! `SPLIT` parts by `Pz::restrict`, against the direct 128-interval sets:
//! wall-clock time, force radii at three `k`, and the contact-constraint
//! bounds summed over the intervals. Both are computed with
//! `wrench_split = 1`; the planner's default (4) does the same split inside
//! `reach_iteration`.
//!
//! `RAYON_NUM_THREADS=1 SPLIT=2 cargo run --release --example time_split`
//! (`START=b` for the second start state). The tracking bounds are fixed
//! (`σ_m = 8.03`, `σ_M = 19.76`, close to the built-in model's certified ones).
use waitr::constraints::ContactConstraint;
use waitr::control::{Gains, TrackingBounds};
use waitr::model::builtin;
use waitr::pz::IndetId;
use waitr::reach::{reach_iteration, ContactWrench, ReachSettings};
use waitr::trajectory::DesiredState;

fn main() {
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let start = match std::env::var("START").ok().as_deref() {
        Some("b") => DesiredState { q: vec![0.5, 0.3, -0.4, -1.0, 0.6, 1.2, -0.3], qd: vec![0.5, -0.3, 0.4, 0.6, -0.5, 0.3, 0.2], qdd: vec![-0.4, 0.3, 0.5, -0.2, 0.1, 0.4, -0.3] },
        _ => DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.2; 7], qdd: vec![0.3; 7] },
    };
    let mut s = ReachSettings::for_model(&model);
    s.input = false;
    s.occupancy_generators = 0;
    s.wrench_split = 1;
    let (mu, rho) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    let mut s64 = s.clone();
    let f: usize = std::env::var("SPLIT").ok().map_or(2, |x| x.parse().unwrap());
    s64.plan.n_t = 128 / f;
    let time = |f: &dyn Fn() -> waitr::reach::ReachSet| {
        let _ = f();
        let t = std::time::Instant::now();
        let r = f();
        (r, t.elapsed())
    };
    let (direct, t128) = time(&|| reach_iteration(&model, &start, &s, &tb).unwrap());
    let (coarse, t64) = time(&|| reach_iteration(&model, &start, &s64, &tb).unwrap());
    let t0 = std::time::Instant::now();
    let mut split = Vec::new();
    for iv in &coarse.intervals {
        let w = iv.wrench();
        let id = IndetId::time(iv.index);
        for j in 0..f {
            let (lo, hi) = (-1.0 + 2.0 * j as f64 / f as f64, -1.0 + 2.0 * (j + 1) as f64 / f as f64);
            let mut half = iv.clone();
            half.wrench = Some(ContactWrench { force: w.force.restrict(id, lo, hi).unwrap(), moment: w.moment.restrict(id, lo, hi).unwrap() });
            split.push(half);
        }
    }
    let t_split = t0.elapsed();
    let kept_time: usize = coarse.intervals.iter().map(|iv| (0..iv.wrench().force.len()).filter(|&m| iv.wrench().force.monomial(m).iter().any(|(v, _)| *v == IndetId::time(iv.index))).count()).sum();
    println!("split {f}: direct 128 intervals {t128:?}; {} intervals {t64:?}; splitting {t_split:?}; force monomials that keep time: {kept_time}", 128 / f);
    let rad = |ivs: &[waitr::reach::IntervalReach], k: &[f64]| -> [f64; 3] {
        let mut acc = [0.0; 3];
        for iv in ivs {
            let sl = iv.wrench().force.slice_k(k).unwrap().sliced.interval();
            for c in 0..3 { acc[c] += sl[c].rad(); }
        }
        acc
    };
    let sums = |ivs: &[waitr::reach::IntervalReach], k: &[f64]| -> [f64; 3] {
        let mut acc = [0.0; 3];
        for iv in ivs {
            let c = ContactConstraint::new(iv, 7, mu, rho, 0.01);
            let v = c.sound_upper(k);
            acc[0] += v.sep; acc[1] += v.slip; acc[2] += v.tip;
        }
        acc
    };
    for kk in 0..3 {
        let k: Vec<f64> = (0..7).map(|j| (((kk * 7 + j) as f64) * 0.618).sin() * 0.8).collect();
        println!("k#{kk}: force radius sums direct {:?} split {:?} unsplit {:?}", rad(&direct.intervals, &k), rad(&split, &k), rad(&coarse.intervals, &k).map(|x| f as f64 * x));
        println!("      h sums (sep, slip, tip) direct {:?} split {:?}", sums(&direct.intervals, &k), sums(&split, &k));
    }
}
