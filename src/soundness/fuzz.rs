//! The properties the fuzz targets (`fuzz/`) assert, as library functions so
//! that `tests/fuzz_corpus.rs` replays every committed corpus file through
//! the same code on the stable toolchain. Each panics when its property fails.

use crate::certificate::{Certificate, Verdict, Verifier, VerifyOptions};
use crate::experiment::World;
use crate::pz::{IndetId, Pz, ReduceOptions, TaylorOptions};

/// Any bytes as URDF: loading never panics; a model that loads is valid
/// (unit axes, ordered limits, non-negative masses) and its dynamics run.
pub fn urdf_load(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = crate::model::load_urdf(text, "fuzz.urdf", &Default::default()) else { return };
    for j in &model.joints {
        let norm: f64 = j.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-9, "axis not normalised");
        if let Some((lo, hi)) = j.position_limit {
            assert!(lo < hi, "limits out of order");
        }
        assert!(j.inertial.mass >= 0.0, "negative mass");
    }
    let z = vec![0.0; model.dof()];
    let alg = crate::spatial::Float;
    let p = model.nominal_params(&alg);
    let _ = crate::dynamics::rnea(&alg, &model, &p, &crate::dynamics::RneaInput { q: &z, qd: &z, qd_aux: None, qdd: &z, gravity: true });
}

/// Any bytes as a world file: parsing and validation against the built-in
/// model never panic; a world that passes prints and parses back to itself.
pub fn world_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(world) = World::from_json(text, "fuzz.json") else { return };
    let model = crate::model::builtin();
    if world.validate(&model, "fuzz.json").is_ok() {
        let back = World::from_json(&serde_json::to_string(&world).expect("worlds serialise"), "again.json").expect("a valid world parses back");
        assert_eq!(back, world, "world round trip");
    }
}

/// Any bytes as a certificate file: parsing never panics; whatever parses
/// has a matching digest (parse → print → parse is the identity), and
/// verification never panics and never proves a plan whose digest was not
/// sealed by the content it covers.
pub fn certificate_verify(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(certs) = Certificate::parse_jsonl(text, "fuzz.jsonl") else { return };
    for c in &certs {
        assert_eq!(c.compute_digest(), c.digest, "parsed certificate with a wrong digest");
        let again = Certificate::from_line(&c.to_line(), "again", 1).expect("a parsed certificate parses back");
        assert_eq!(&again, c);
    }
    if certs.len() <= 4 {
        let model = crate::model::builtin();
        let tb = crate::control::TrackingBounds::certified(&model).expect("embedded certificate");
        let v = Verifier::new(&model, tb.sigma_m, tb.sigma_max, VerifyOptions { max_cells: 512, ..VerifyOptions::default() });
        for r in v.verify_all(&certs) {
            // A certificate of another model can never be proved for this one.
            let c = &certs.iter().find(|c| c.iteration == r.iteration).expect("report of a certificate");
            if c.model_digest != model.digest() {
                assert_ne!(r.verdict, Verdict::Proved, "proved a certificate of another model");
            }
        }
    }
}

fn take(data: &mut &[u8]) -> Option<f64> {
    if data.len() < 8 {
        return None;
    }
    let (a, b) = data.split_at(8);
    *data = b;
    let x = f64::from_le_bytes(a.try_into().expect("8 bytes"));
    x.is_finite().then_some(x.clamp(-1e6, 1e6))
}

/// Bytes → two scalar PZs and an operation; the result keeps its
/// invariants, and its interval hull contains the polynomial's value at the
/// box's vertices (float evaluation, with a rounding allowance; the exact
/// checks are in `tests/pz_soundness.rs`).
pub fn pz_ops(bytes: &[u8]) {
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
        pzs.push(Pz::from_terms([c], &terms, [0.0]).expect("finite terms"));
    }
    let ops = data.first().copied().unwrap_or(0);
    let (p, q) = (&pzs[0], &pzs[1]);
    let out = match ops % 6 {
        0 => p.add(q),
        1 => p.mul(q),
        2 => p.sin(&TaylorOptions::default()),
        3 => p.cos(&TaylorOptions { degree: 3, ..TaylorOptions::default() }),
        4 => p.reduce(&ReduceOptions { max_monomials: 2, ..ReduceOptions::default() }),
        _ => p.slice(&[(IndetId::k(0), 0.5)]).expect("slice of a known indeterminate"),
    };
    out.check_invariants().expect("invariants");
    let iv = out.to_interval();
    for v in [-1.0, 1.0] {
        let x = out.eval(|_| v)[0];
        let slack = 1e-9 * (1.0 + x.abs());
        assert!(iv.lo() - slack <= x && x <= iv.hi() + slack, "{x} outside {iv}");
    }
}
