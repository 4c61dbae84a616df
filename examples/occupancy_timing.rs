//! The criterion row "occupancy of 11 boxes without the wrench" as a plain
//! loop, for profilers and for comparing two builds side by side
//! (`reports/bench/reach.md`): the same start, settings and tracking bounds
//! as `benches/reach.rs`. Prints a digest of every swept box (generators and
//! centre polynomials, bit for bit), the generators' absolute sums, and the
//! median and minimum time of `N` runs (default 50).
//!
//! `RAYON_NUM_THREADS=1 cargo run --release --example occupancy_timing`
//! (`CAP=n` sets the pose chain's monomial cap, `SPLIT=n` the group size).

// The binary's allocator, as in the benchmarks.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use waitr::control::{Gains, TrackingBounds};
use waitr::model::builtin;
use waitr::reach::{reach_iteration, ReachSettings};
use waitr::trajectory::DesiredState;

fn env(name: &str) -> Option<usize> {
    std::env::var(name).ok().map(|x| x.parse().unwrap_or_else(|_| panic!("{name}: a number")))
}

fn main() {
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let start = DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.2; 7], qdd: vec![0.3; 7] };
    let mut s = ReachSettings::for_model(&model);
    s.input = false;
    s.wrench = false;
    if let Some(cap) = env("CAP") {
        s.occupancy_reduce.max_monomials = cap;
    }
    if let Some(split) = env("SPLIT") {
        s.occupancy_split = split;
    }
    let r = reach_iteration(&model, &start, &s, &tb).unwrap();
    // FNV-1a over the generators' bits and the centres' shortest round-trip
    // text (which fixes every float).
    let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |bytes: &[u8]| bytes.iter().for_each(|&b| digest = (digest ^ b as u64).wrapping_mul(0x100_0000_01b3));
    let (mut boxes, mut sum) = (0usize, 0.0f64);
    for o in r.intervals.iter().flat_map(|iv| iv.occupancy.iter()) {
        boxes += 1;
        for g in &o.generators {
            g.iter().for_each(|x| mix(&x.to_bits().to_le_bytes()));
            sum += g[0].abs() + g[1].abs() + g[2].abs();
        }
        o.center.iter().for_each(|c| mix(format!("{c:?}").as_bytes()));
    }
    println!("{boxes} swept boxes, digest {digest:016x}, generator sums {sum:.4} m (mean {:.4} m)", sum / boxes as f64);
    let n = env("N").unwrap_or(50).max(1);
    let mut ms: Vec<f64> = (0..n)
        .map(|_| {
            let t = std::time::Instant::now();
            std::hint::black_box(reach_iteration(&model, &start, &s, &tb).unwrap());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!("median {:.2} ms, min {:.2} ms over {n} runs", ms[n / 2], ms[0]);
}
