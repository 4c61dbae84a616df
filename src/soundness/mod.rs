//! Layer 9: the soundness campaign (`waitr soundness`). Each claim samples
//! true values — points of the indeterminate box, true parameters in the
//! model's box, tracking errors within their bounds, whole closed-loop
//! rollouts of the true system — and counts how many escape the enclosure
//! that claims to contain them. The CI suites call the same claims at small
//! sample counts with fixed seeds (`tests/soundness.rs`); the campaign runs
//! them at scale with a random seed it prints, so an escape can be replayed.
//!
//! True values are evaluated in floating point (the RNEA, the plan); an
//! escape is counted only when the float value lies outside the enclosure
//! by more than `TRUTH_TOLERANCE` relative, a bound on the float
//! evaluation's own error for these well-conditioned computations.

mod claims;
pub mod fuzz;

pub use claims::{CLAIMS, TRUTH_TOLERANCE};

use rayon::prelude::*;

/// What one claim's run found.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClaimReport {
    pub name: String,
    /// What the claim says, in one line.
    pub statement: String,
    pub samples: u64,
    pub escapes: u64,
    /// Mean ratio of the enclosure's width to the sampled range (≥ 1; 1 is
    /// tight), where the claim measures it.
    pub tightness: Option<f64>,
    /// The first escape, with everything needed to replay it.
    pub reproducer: Option<String>,
    pub seed: u64,
    pub seconds: f64,
}

/// One claim: a name, a statement, a relative cost per sample, and the
/// sampler `(seed, samples) -> report`.
pub struct Claim {
    pub name: &'static str,
    pub statement: &'static str,
    /// Share of the campaign's samples this claim gets (weights are normalised).
    pub weight: f64,
    pub run: fn(seed: u64, samples: u64) -> ClaimReport,
}

/// The seed of claim `name` in a campaign with seed `seed`.
pub fn claim_seed(seed: u64, name: &str) -> u64 {
    name.bytes().fold(seed ^ 0x9e37_79b9_7f4a_7c15, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// Run every claim (in parallel) with about `samples` samples in total.
/// `progress(done, total)` is called as claims finish.
pub fn run_campaign(samples: u64, seed: u64, only: Option<&[String]>, progress: &(dyn Fn(usize, usize) + Sync)) -> Vec<ClaimReport> {
    let chosen: Vec<&Claim> = CLAIMS.iter().filter(|c| only.is_none_or(|o| o.iter().any(|n| n == c.name))).collect();
    let total_w: f64 = chosen.iter().map(|c| c.weight).sum();
    let done = std::sync::atomic::AtomicUsize::new(0);
    progress(0, chosen.len());
    let mut reports: Vec<ClaimReport> = chosen
        .par_iter()
        .map(|c| {
            let n = ((samples as f64 * c.weight / total_w).ceil() as u64).max(1);
            let t0 = std::time::Instant::now();
            let mut r = (c.run)(claim_seed(seed, c.name), n);
            r.seconds = t0.elapsed().as_secs_f64();
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, chosen.len());
            r
        })
        .collect();
    reports.sort_by(|a, b| a.name.cmp(&b.name));
    reports
}

/// The campaign's Markdown report.
pub fn report_markdown(reports: &[ClaimReport], seed: u64, machine: &str, date: &str) -> String {
    let samples: u64 = reports.iter().map(|r| r.samples).sum();
    let escapes: u64 = reports.iter().map(|r| r.escapes).sum();
    let mut s = format!("# Soundness campaign\n\n`waitr soundness --seed {seed}`: {samples} samples in all, {escapes} escapes. Machine: {machine}. Date: {date}.\n\n| claim | samples | escapes | tightness (enclosure width / sampled range) | seconds |\n|---|---|---|---|---|\n");
    for r in reports {
        let t = r.tightness.map_or("—".into(), |t| format!("{t:.2}"));
        s.push_str(&format!("| `{}` | {} | {} | {} | {:.1} |\n", r.name, r.samples, r.escapes, t, r.seconds));
    }
    s.push_str("\n## Claims\n\n");
    for r in reports {
        s.push_str(&format!("- `{}`: {}\n", r.name, r.statement));
        if let Some(rep) = &r.reproducer {
            s.push_str(&format!("  - first escape: {rep}\n"));
        }
    }
    s
}
