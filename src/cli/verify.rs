//! `waitr verify PATH`: re-check a trial's certificates with the independent
//! verifier. Exit 0 iff every certificate is Proved, 1 if any is Refuted or
//! Unknown, 2 on bad input (missing, empty, invalid or truncated file).

use super::args::{bad_input, ModelArgs};
use crate::certificate::{Certificate, Verdict, Verifier, VerifyOptions};
use crate::dynamics::{eigen_bounds_cached, EigenBoundOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct VerifyArgs {
    /// A `certificates.jsonl` file, or a directory containing one.
    pub path: String,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Deepest time bisection per interval.
    #[arg(long, default_value_t = 6)]
    pub max_depth: u32,
    /// Bisections of the tracking-error box per interval.
    #[arg(long, default_value_t = 8)]
    pub state_depth: u32,
    /// Interval cells evaluated per certificate before refinement stops.
    #[arg(long, default_value_t = 8000)]
    pub max_cells: usize,
    #[arg(long)]
    pub json: bool,
}

fn certificate_file(path: &str) -> PathBuf {
    let p = Path::new(path);
    if p.is_dir() {
        p.join("certificates.jsonl")
    } else {
        p.to_path_buf()
    }
}

pub fn run(a: &VerifyArgs) -> ExitCode {
    let file = certificate_file(&a.path);
    let name = file.display().to_string();
    let text = match std::fs::read_to_string(&file) {
        Ok(t) => t,
        Err(e) => return bad_input(&crate::Error::input(format!("{name}: cannot read: {e}"))),
    };
    let certs = match Certificate::parse_jsonl(&text, &name) {
        Ok(c) => c,
        Err(e) => return bad_input(&e),
    };
    let model = match a.model.load() {
        Ok(m) => m,
        Err(e) => return bad_input(&e),
    };
    let cache = (a.model.model != "builtin").then(|| PathBuf::from(format!("{}.eigen.json", a.model.model)));
    let (eig, _) = match eigen_bounds_cached(&model, cache.as_deref(), &EigenBoundOptions::default()) {
        Ok(b) => b,
        Err(e) => return bad_input(&e),
    };
    let verifier = Verifier::new(&model, eig.sigma_m, eig.sigma_max, VerifyOptions { max_depth: a.max_depth, state_depth: a.state_depth, max_cells: a.max_cells, ..VerifyOptions::default() });
    let reports = verifier.verify_all(&certs);
    let count = |v: Verdict| reports.iter().filter(|r| r.verdict == v).count();
    let (proved, refuted, unknown) = (count(Verdict::Proved), count(Verdict::Refuted), count(Verdict::Unknown));
    if a.json {
        let list: Vec<serde_json::Value> = reports
            .iter()
            .map(|r| {
                let families: serde_json::Map<String, serde_json::Value> = r.families.iter().map(|(n, f)| (n.clone(), serde_json::to_value(f).expect("serialisable"))).collect();
                serde_json::json!({
                    "iteration": r.iteration, "decision": r.decision, "verdict": r.verdict,
                    "families": families, "checks": r.checks, "continues": r.continues,
                    "failure": r.failure(), "cells": r.cells, "seconds": r.seconds,
                })
            })
            .collect();
        println!("{}", serde_json::json!({"file": name, "certificates": list, "proved": proved, "refuted": refuted, "unknown": unknown}));
    } else {
        for r in &reports {
            match r.failure() {
                None => println!("{}: {} ({:.3} s)", r.iteration, r.verdict, r.seconds),
                Some(why) => println!("{}: {} — {why} ({:.3} s)", r.iteration, r.verdict, r.seconds),
            }
        }
        println!("{name}: {} certificates: {proved} proved, {refuted} refuted, {unknown} unknown", reports.len());
    }
    if proved == reports.len() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
