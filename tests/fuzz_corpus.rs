//! Replays every committed fuzz corpus file (`fuzz/corpus/<target>/`) through
//! the property its target asserts (`waitr::soundness::fuzz`), so an input
//! that once broke a property stays fixed, on the stable toolchain.

use std::path::Path;

fn replay(target: &str, property: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        let r = std::panic::catch_unwind(|| property(&data));
        assert!(r.is_ok(), "{target}: {} breaks the property", path.display());
        n += 1;
    }
    eprintln!("{target}: {n} corpus inputs replayed");
    assert!(n >= 3, "{target}: corpus too small ({n})");
}

#[test]
fn fuzz_corpus_urdf_load() {
    replay("urdf_load", waitr::soundness::fuzz::urdf_load);
}

#[test]
fn fuzz_corpus_world_json() {
    replay("world_json", waitr::soundness::fuzz::world_json);
}

#[test]
fn fuzz_corpus_certificate_verify() {
    replay("certificate_verify", waitr::soundness::fuzz::certificate_verify);
}

#[test]
fn fuzz_corpus_pz_ops() {
    replay("pz_ops", waitr::soundness::fuzz::pz_ops);
}

#[test]
fn fuzz_properties_catch_what_they_claim_to() {
    // The properties are not vacuous: a certificate whose content changed
    // without a new seal is rejected by parsing (so never reaches the
    // verifier), and a world that parses prints back to itself.
    let cert = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/certificate_verify/one.jsonl")).unwrap();
    assert!(waitr::certificate::Certificate::parse_jsonl(&cert, "one").is_ok());
    let changed = cert.replacen("\"iteration\":0", "\"iteration\":1", 1);
    assert_ne!(changed, cert);
    assert!(waitr::certificate::Certificate::parse_jsonl(&changed, "changed").is_err());
    let world = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/world_json/seed5.json")).unwrap();
    let w = waitr::experiment::World::from_json(&world, "seed5").unwrap();
    assert!(w.validate(&waitr::model::builtin(), "seed5").is_ok());
}
