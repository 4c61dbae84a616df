//! Criterion benchmarks of the PZ hot paths. Results: `reports/bench/pz.md`.
//!
//! Monomial-product throughput = (n_p + 1)(n_q + 1) pairs / median time.

// The binary's allocator (`src/main.rs`): the benchmarks time what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use waitr::pz::*;

/// Deterministic pseudo-random PZ with `m` distinct monomials over `vars`
/// indeterminates (7 trajectory parameters, then time and tracking errors).
fn bench_pz<const N: usize>(m: usize, vars: usize, seed: u64) -> Pz<N> {
    let ids: Vec<IndetId> = (0..vars)
        .map(|i| match i {
            0..=6 => IndetId::k(i),
            7 => IndetId::time(0),
            _ => IndetId::tracking_pos(i - 8),
        })
        .collect();
    let mut s = seed;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let mut terms = Vec::new();
    let mut seen = std::collections::HashSet::new();
    while terms.len() < m {
        let nv = 1 + (next() % 3) as usize;
        let mut mono: Vec<(IndetId, u8)> = Vec::new();
        for _ in 0..nv {
            let v = ids[(next() % vars as u64) as usize];
            if !mono.iter().any(|(u, _)| *u == v) {
                mono.push((v, 1 + (next() % 3) as u8));
            }
        }
        mono.sort();
        if seen.insert(mono.clone()) {
            let g: [f64; N] = std::array::from_fn(|_| (next() % 1000) as f64 / 1000.0 - 0.5);
            terms.push((mono, g));
        }
    }
    Pz::from_terms([0.3; N], &terms, [1e-3; N]).unwrap()
}

fn products(c: &mut Criterion) {
    let a: Pz<1> = bench_pz(50, 9, 1);
    let b: Pz<1> = bench_pz(50, 9, 2);
    c.bench_function("scalar product 50x50 (9 vars, 1 word)", |bch| bch.iter(|| black_box(&a).mul(black_box(&b))));
    let a12: Pz<1> = bench_pz(50, 12, 1);
    let b12: Pz<1> = bench_pz(50, 12, 2);
    c.bench_function("scalar product 50x50 (12 vars, 2 words)", |bch| bch.iter(|| black_box(&a12).mul(black_box(&b12))));
    let ma: Pz<9> = bench_pz(50, 9, 3);
    let mb: Pz<9> = bench_pz(50, 9, 4);
    c.bench_function("matrix product 50x50 (3x3 coefficients)", |bch| bch.iter(|| black_box(&ma).mul_mat(black_box(&mb))));
    let v: Pz<3> = bench_pz(50, 9, 5);
    c.bench_function("matrix-vector product 50x50", |bch| bch.iter(|| black_box(&ma).mul_vec(black_box(&v))));
}

fn enclosures(c: &mut Criterion) {
    let q: Pz<1> = bench_pz::<1>(10, 9, 6).scale(0.05).add_const([0.7]);
    for degree in [2u32, 4] {
        let opts = TaylorOptions { degree, remainder: RemainderAs::Independent };
        c.bench_function(&format!("sin enclosure degree {degree} (10 monomials)"), |bch| bch.iter(|| black_box(&q).sin(&opts)));
        c.bench_function(&format!("cos enclosure degree {degree} (10 monomials)"), |bch| bch.iter(|| black_box(&q).cos(&opts)));
    }
    let opts = TaylorOptions::default();
    c.bench_function("rotation about z (degree 2)", |bch| bch.iter(|| black_box(&q).rotation([0.0, 0.0, 1.0], &opts, &opts)));
    let big: Pz<3> = bench_pz(2500, 12, 7);
    let red = ReduceOptions { threshold: 2e-4, max_monomials: 100, ..ReduceOptions::default() };
    c.bench_function("reduce 2500 -> 100 monomials (3-vector)", |bch| bch.iter(|| black_box(&big).reduce(&red)));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1));
    targets = products, enclosures
}
criterion_main!(benches);
