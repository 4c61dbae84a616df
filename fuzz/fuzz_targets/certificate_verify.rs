//! Fuzz target `certificate_verify`: the property is `waitr::soundness::fuzz::certificate_verify` (shared
//! with `tests/fuzz_corpus.rs`, which replays the committed corpus).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| waitr::soundness::fuzz::certificate_verify(data));
