//! Bytes → two scalar PZs and a sequence of operations; every result keeps the
//! invariants, and its interval hull contains the polynomial's value at the
//! box's vertices (checked with a rounding allowance, since evaluation here
//! is in floating point; the exact checks live in tests/pz_soundness.rs).
#![no_main]
use libfuzzer_sys::fuzz_target;
use waitr::pz::{IndetId, Pz, ReduceOptions, TaylorOptions};

fn take(data: &mut &[u8]) -> Option<f64> {
    if data.len() < 8 {
        return None;
    }
    let (a, b) = data.split_at(8);
    *data = b;
    let x = f64::from_le_bytes(a.try_into().unwrap());
    x.is_finite().then_some(x.clamp(-1e6, 1e6))
}

fuzz_target!(|bytes: &[u8]| {
    let mut data = bytes;
    let mut pzs = Vec::new();
    for _ in 0..2 {
        let c = take(&mut data).unwrap_or(0.0);
        let mut terms = Vec::new();
        for t in 0..4 {
            let Some(g) = take(&mut data) else { break };
            let e = data.first().copied().unwrap_or(1) % 4 + 1;
            terms.push((vec![(IndetId::k(t % 3), e)], [g]));
        }
        pzs.push(Pz::from_terms([c], &terms, [0.0]).unwrap());
    }
    let ops = data.first().copied().unwrap_or(0);
    let (p, q) = (&pzs[0], &pzs[1]);
    let out = match ops % 6 {
        0 => p.add(q),
        1 => p.mul(q),
        2 => p.sin(&TaylorOptions::default()),
        3 => p.cos(&TaylorOptions { degree: 3, ..TaylorOptions::default() }),
        4 => p.reduce(&ReduceOptions { max_monomials: 2, ..ReduceOptions::default() }),
        _ => p.slice(&[(IndetId::k(0), 0.5)]).unwrap(),
    };
    out.check_invariants().unwrap();
    let iv = out.to_interval();
    for v in [-1.0, 1.0] {
        let x = out.eval(|_| v)[0];
        let slack = 1e-9 * (1.0 + x.abs());
        assert!(iv.lo() - slack <= x && x <= iv.hi() + slack, "{x} outside {iv}");
    }
});
