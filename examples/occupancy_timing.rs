//! The criterion row "occupancy of 11 boxes without the wrench" as a plain
//! loop, for profilers and for comparing two builds side by side
//! (`reports/bench/reach.md`): the same start, settings and tracking bounds
//! as `benches/reach.rs`. Prints a digest of every swept box (generators and
//! centre polynomials, bit for bit), the generators' absolute sums, and the
//! median and minimum time of `N` runs (default 50).
//!
//! `RAYON_NUM_THREADS=1 cargo run --release --example occupancy_timing`
//! (`CAP=n` sets the pose chain's monomial cap, `SPLIT=n` the group size,
//! `THRESH=x` its reduction threshold, `CUTOFF=x` the products' cutoff;
//! `ALONE=1` times `forward_occupancy` instead, the same sets without the
//! mismatch and Coriolis bounds; `AMONG=1` then times it among the
//! benchmark's 10 obstacles, and the collision set built from it, apart,
//! with a digest of the set's facets; `SETS=m` then builds the set m more
//! times, for instruction counts per build).

// The binary's allocator, as in the benchmarks.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[path = "../benches/common/obstacles.rs"]
mod obstacles;

use waitr::constraints::CollisionSet;
use waitr::control::{Gains, TrackingBounds};
use waitr::model::builtin;
use waitr::reach::{forward_occupancy, reach_iteration, ReachSettings};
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
    if let Ok(x) = std::env::var("THRESH") {
        s.occupancy_reduce.threshold = x.parse().unwrap();
    }
    if let Ok(x) = std::env::var("CUTOFF") {
        s.cutoff = x.parse().unwrap();
    }
    if let Some(split) = env("SPLIT") {
        s.occupancy_split = split;
    }
    let r = reach_iteration(&model, &start, &s, &tb).unwrap();
    // FNV-1a over the generators' bits and the centres' shortest round-trip
    // text (which fixes every float).
    let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |bytes: &[u8]| bytes.iter().for_each(|&b| digest = (digest ^ b as u64).wrapping_mul(0x100_0000_01b3));
    // The support `Σ_l |d·g_l|` in 64 fixed unit directions, summed: a
    // tightness measure that boxing choices move (the plain sums of |g| they
    // leave as they are).
    let directions: Vec<[f64; 3]> = (0..64)
        .map(|i| {
            let (z, a) = (1.0 - (2 * i + 1) as f64 / 64.0, i as f64 * 2.399_963);
            let s = (1.0 - z * z).sqrt();
            [s * a.cos(), s * a.sin(), z]
        })
        .collect();
    let (mut boxes, mut sum, mut support) = (0usize, 0.0f64, 0.0f64);
    for o in r.intervals.iter().flat_map(|iv| iv.occupancy.iter()) {
        boxes += 1;
        for g in &o.generators {
            g.iter().for_each(|x| mix(&x.to_bits().to_le_bytes()));
            sum += g[0].abs() + g[1].abs() + g[2].abs();
            support += directions.iter().map(|d| (d[0] * g[0] + d[1] * g[1] + d[2] * g[2]).abs()).sum::<f64>() / 64.0;
        }
        o.center.iter().for_each(|c| mix(format!("{c:?}").as_bytes()));
    }
    println!("{boxes} swept boxes, digest {digest:016x}, generator sums {sum:.4} m (mean {:.4} m), mean support {:.6} m", sum / boxes as f64, support / boxes as f64);
    let n = env("N").unwrap_or(50).max(1);
    let alone = env("ALONE").is_some_and(|a| a > 0);
    let mut ms: Vec<f64> = (0..n)
        .map(|_| {
            let t = std::time::Instant::now();
            if alone {
                std::hint::black_box(forward_occupancy(&model, &start, &s, &tb, None).unwrap());
            } else {
                std::hint::black_box(reach_iteration(&model, &start, &s, &tb).unwrap());
            }
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!("median {:.2} ms, min {:.2} ms over {n} runs", ms[n / 2], ms[0]);
    if env("AMONG").is_some_and(|a| a > 0) {
        // The benchmark's 10 obstacles, 0.15 m beside interval 64's boxes:
        // the screened forward occupancy and the collision set, timed apart.
        let full = reach_iteration(&model, &start, &ReachSettings { wrench: true, ..s.clone() }, &tb).unwrap();
        let centres: Vec<[f64; 3]> = full.intervals[64].occupancy.iter().map(|o| o.center_at(&[0.0; 7])).collect();
        let obstacles = obstacles::beside(&centres);
        let (mut occ_ms, mut set_ms) = (Vec::new(), Vec::new());
        let mut kept = (0, 0);
        let mut facet_digest: u64 = 0;
        for _ in 0..n {
            let t = std::time::Instant::now();
            let occ = forward_occupancy(&model, &start, &s, &tb, Some(&obstacles)).unwrap();
            occ_ms.push(t.elapsed().as_secs_f64() * 1e3);
            let t = std::time::Instant::now();
            let set = CollisionSet::new(occ.iter().flatten(), &obstacles);
            set_ms.push(t.elapsed().as_secs_f64() * 1e3);
            kept = (occ.iter().map(Vec::len).sum::<usize>(), set.len());
            // FNV-1a over every facet's normal and offset, bit for bit.
            facet_digest = 0xcbf2_9ce4_8422_2325;
            for (nrm, d) in set.groups().iter().flat_map(|g| &g.constraints).flat_map(|c| c.facets()) {
                nrm.iter().chain([&d]).for_each(|x| facet_digest = (facet_digest ^ x.to_bits()).wrapping_mul(0x100_0000_01b3));
            }
        }
        // `SETS=m` builds the set m more times from one occupancy: the
        // difference of two runs' instruction totals over the difference of
        // their m is one build's count, free of the rest.
        if let Some(extra) = env("SETS") {
            let occ = forward_occupancy(&model, &start, &s, &tb, Some(&obstacles)).unwrap();
            for _ in 0..extra {
                std::hint::black_box(CollisionSet::new(occ.iter().flatten(), &obstacles));
            }
        }
        occ_ms.sort_by(f64::total_cmp);
        set_ms.sort_by(f64::total_cmp);
        println!("among 10 obstacles: {} swept boxes, {} constraints, facet digest {facet_digest:016x}; forward occupancy median {:.2} ms, collision set median {:.2} ms", kept.0, kept.1, occ_ms[n / 2], set_ms[n / 2]);
    }
}
