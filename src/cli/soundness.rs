//! `waitr soundness`: the randomized soundness campaign over every enclosure.

use crate::experiment::write_atomic;
use crate::soundness::{report_markdown, run_campaign, CLAIMS};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct SoundnessArgs {
    /// Samples in total, shared among the claims by their weights.
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Campaign seed (default: random, printed so an escape can be replayed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Only these claims (comma-separated names).
    #[arg(long)]
    pub claims: Option<String>,
    /// Where `soundness.md` and `soundness.json` go.
    #[arg(long, default_value = "soundness-out")]
    pub out: PathBuf,
    #[arg(long)]
    pub quiet: bool,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &SoundnessArgs) -> ExitCode {
    let only: Option<Vec<String>> = a.claims.as_ref().map(|c| c.split(',').map(|s| s.trim().to_string()).collect());
    if let Some(names) = &only {
        if let Some(bad) = names.iter().find(|n| !CLAIMS.iter().any(|c| c.name == n.as_str())) {
            let known: Vec<&str> = CLAIMS.iter().map(|c| c.name).collect();
            return super::args::bad_input(&crate::Error::input(format!("--claims: unknown claim '{bad}' (known: {})", known.join(", "))));
        }
    }
    if a.samples == 0 {
        return super::args::bad_input(&crate::Error::input("--samples: must be at least 1"));
    }
    let seed = a.seed.unwrap_or_else(|| std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64));
    if !a.json {
        eprintln!("soundness campaign: seed {seed}, {} samples", a.samples);
    }
    let bar = (!a.quiet && !a.json).then(|| indicatif::ProgressBar::new(0));
    let progress = |done: usize, total: usize| {
        if let Some(b) = &bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    };
    let t0 = std::time::Instant::now();
    let reports = run_campaign(a.samples, seed, only.as_deref(), &progress);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let samples: u64 = reports.iter().map(|r| r.samples).sum();
    let escapes: u64 = reports.iter().map(|r| r.escapes).sum();
    let (machine, date) = (super::args::machine(), super::args::today());
    let doc = serde_json::json!({"seed": seed, "samples": samples, "escapes": escapes, "seconds": t0.elapsed().as_secs_f64(), "claims": reports});
    let written = write_atomic(&a.out.join("soundness.json"), &serde_json::to_string_pretty(&doc).expect("json")).and_then(|_| write_atomic(&a.out.join("soundness.md"), &report_markdown(&reports, seed, &machine, date.trim())));
    if let Err(e) = written {
        return super::args::bad_input(&e);
    }
    if a.json {
        println!("{doc}");
    } else {
        for r in &reports {
            println!("{:26} {:>12} samples {:>4} escapes", r.name, r.samples, r.escapes);
            if let Some(rep) = &r.reproducer {
                println!("  first escape: {rep}");
            }
        }
        println!("seed {seed}: {samples} samples, {escapes} escapes in {:.0} s; wrote {}/soundness.md", t0.elapsed().as_secs_f64(), a.out.display());
    }
    if escapes > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
