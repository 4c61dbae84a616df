//! The soundness campaign's claims at CI scale with fixed seeds: every claim
//! checks samples (and fails if it checked too few) and finds no escape.
//! `waitr soundness` runs the same code at scale with a random seed.

use waitr::soundness::{run_campaign, CLAIMS};

fn claim(name: &str, samples: u64, min: u64) {
    let c = CLAIMS.iter().find(|c| c.name == name).expect("known claim");
    let r = (c.run)(20261214, samples);
    eprintln!("{name}: {} samples, {} escapes, tightness {:?}", r.samples, r.escapes, r.tightness);
    assert!(r.samples >= min, "{name} checked only {} samples", r.samples);
    assert_eq!(r.escapes, 0, "{name}: {}", r.reproducer.unwrap_or_default());
}

#[test]
fn soundness_pz_operations() {
    claim("pz_operations", 60_000, 60_000);
}

#[test]
fn soundness_trajectory_enclosure() {
    claim("trajectory_enclosure", 50_000, 50_000);
}

#[test]
fn soundness_interval_rnea() {
    claim("interval_rnea", 50_000, 50_000);
}

#[test]
fn soundness_reach_wrench() {
    claim("reach_wrench", 18_000, 18_000);
}

#[test]
fn soundness_occupancy() {
    claim("occupancy", 17_000, 10_000);
}

#[test]
fn soundness_closed_loop_tracking() {
    claim("closed_loop_tracking", 28_000, 28_000);
}

#[test]
fn soundness_input_bounds() {
    claim("input_bounds", 40_000, 40_000);
}

#[test]
fn soundness_certificate_verification() {
    // Samples count only steps under Proved certificates: at least one plan
    // must have been proved and rolled out.
    claim("certificate_verification", 8_000, 1_000);
}

#[test]
fn soundness_campaign_is_deterministic_for_a_seed() {
    let only = vec!["trajectory_enclosure".to_string(), "interval_rnea".to_string()];
    let a = run_campaign(2_000, 7, Some(&only), &|_, _| {});
    let b = run_campaign(2_000, 7, Some(&only), &|_, _| {});
    assert_eq!(a.len(), 2);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((x.samples, x.escapes, x.tightness), (y.samples, y.escapes, y.tightness));
        assert!(x.samples > 0);
    }
}
