//! `waitr verify PATH`: re-check a trial's certificates with the independent
//! verifier, or every trial's below a directory (an experiment's output).
//! Exit 0 iff every certificate is Proved, 1 if any is Refuted or Unknown,
//! 2 on bad input (missing, empty, invalid or truncated file, in any of them).

use super::args::{bad_input, ModelArgs};
use crate::certificate::{Certificate, CertificateReport, Verdict, Verifier, VerifyOptions};
use crate::dynamics::{eigen_bounds_cached, EigenBoundOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct VerifyArgs {
    /// A `certificates.jsonl` file, a directory containing one, or a directory
    /// with them below it (e.g. `experiment-out`: every trial is verified).
    pub path: String,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Deepest time bisection per interval.
    #[arg(long, default_value_t = VerifyOptions::default().max_depth)]
    pub max_depth: u32,
    /// Bisections of the tracking-error box per interval.
    #[arg(long, default_value_t = VerifyOptions::default().state_depth)]
    pub state_depth: u32,
    /// Interval cells evaluated per certificate before refinement stops.
    #[arg(long, default_value_t = VerifyOptions::default().max_cells)]
    pub max_cells: usize,
    #[arg(long)]
    pub json: bool,
}

/// The certificate files `path` names: the file itself, a directory's
/// `certificates.jsonl`, or else every `certificates.jsonl` below the
/// directory (an experiment's output), in path order; and whether it was
/// the search below a directory.
fn certificate_files(path: &str) -> crate::Result<(Vec<PathBuf>, bool)> {
    let p = Path::new(path);
    if !p.is_dir() {
        return Ok((vec![p.to_path_buf()], false));
    }
    let own = p.join("certificates.jsonl");
    if own.exists() {
        return Ok((vec![own], false));
    }
    let mut found = Vec::new();
    let mut dirs = vec![p.to_path_buf()];
    while let Some(d) = dirs.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| crate::Error::input(format!("{}: cannot read the directory: {e}", d.display())))?;
        for entry in entries {
            let entry = entry.map_err(|e| crate::Error::input(format!("{}: cannot read the directory: {e}", d.display())))?;
            let child = entry.path();
            // Not followed through symbolic links, so a link loop cannot trap the search.
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                dirs.push(child);
            } else if child.file_name().is_some_and(|n| n == "certificates.jsonl") {
                found.push(child);
            }
        }
    }
    if found.is_empty() {
        return Err(crate::Error::input(format!("{path}: no certificates.jsonl in the directory or below it")));
    }
    found.sort();
    Ok((found, true))
}

fn report_json(r: &CertificateReport) -> serde_json::Value {
    let families: serde_json::Map<String, serde_json::Value> = r.families.iter().map(|(n, f)| (n.clone(), serde_json::to_value(f).expect("serialisable"))).collect();
    serde_json::json!({
        "iteration": r.iteration, "decision": r.decision, "verdict": r.verdict,
        "families": families, "checks": r.checks, "continues": r.continues,
        "failure": r.failure(), "cells": r.cells, "seconds": r.seconds,
    })
}

/// Proved, refuted and unknown counts.
fn counts(reports: &[CertificateReport]) -> (usize, usize, usize) {
    let count = |v: Verdict| reports.iter().filter(|r| r.verdict == v).count();
    (count(Verdict::Proved), count(Verdict::Refuted), count(Verdict::Unknown))
}

pub fn run(a: &VerifyArgs) -> ExitCode {
    // Every file is read and parsed before any is verified: bad input anywhere
    // stops the command before it prints a result.
    let (files, tree) = match certificate_files(&a.path) {
        Ok(f) => f,
        Err(e) => return bad_input(&e),
    };
    let mut parsed = Vec::with_capacity(files.len());
    for file in &files {
        let name = file.display().to_string();
        let text = match std::fs::read_to_string(file) {
            Ok(t) => t,
            Err(e) => return bad_input(&crate::Error::input(format!("{name}: cannot read: {e}"))),
        };
        match Certificate::parse_jsonl(&text, &name) {
            Ok(c) => parsed.push((name, c)),
            Err(e) => return bad_input(&e),
        }
    }
    let model = match a.model.load() {
        Ok(m) => m,
        Err(e) => return bad_input(&e),
    };
    let cache = (a.model.model != "builtin").then(|| PathBuf::from(format!("{}.eigen.json", a.model.model)));
    let (eig, _) = match eigen_bounds_cached(&model, cache.as_deref(), &EigenBoundOptions::default()) {
        Ok(b) => b,
        Err(e) => return bad_input(&e),
    };
    if let Err(e) = eig.require_positive(&model.source) {
        return bad_input(&e);
    }
    let verifier = Verifier::new(&model, eig.sigma_m, eig.sigma_max, VerifyOptions { max_depth: a.max_depth, state_depth: a.state_depth, max_cells: a.max_cells, ..VerifyOptions::default() });
    let (mut total, mut sums) = (0usize, (0usize, 0usize, 0usize));
    let mut file_values = Vec::new();
    // A whole experiment takes most of an hour: progress on stderr (drawn
    // only on a terminal), advanced file by file.
    let bar = tree.then(|| {
        let b = indicatif::ProgressBar::new(parsed.iter().map(|(_, c)| c.len() as u64).sum());
        b.set_style(indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} certificates (eta {eta})").expect("template").progress_chars("=> "));
        b
    });
    let say = |line: String| match &bar {
        Some(b) => b.suspend(|| println!("{line}")),
        None => println!("{line}"),
    };
    for (name, certs) in &parsed {
        let reports = verifier.verify_all(certs);
        if let Some(b) = &bar {
            b.inc(certs.len() as u64);
        }
        let (proved, refuted, unknown) = counts(&reports);
        total += reports.len();
        sums = (sums.0 + proved, sums.1 + refuted, sums.2 + unknown);
        if a.json {
            let list: Vec<serde_json::Value> = reports.iter().map(report_json).collect();
            file_values.push(serde_json::json!({"file": name, "certificates": list, "proved": proved, "refuted": refuted, "unknown": unknown}));
        } else {
            for r in &reports {
                match r.failure() {
                    None if tree => {}
                    None => say(format!("{}: {} ({:.3} s)", r.iteration, r.verdict, r.seconds)),
                    Some(why) => say(format!("{}{}: {} — {why} ({:.3} s)", if tree { "  " } else { "" }, r.iteration, r.verdict, r.seconds)),
                }
            }
            say(format!("{name}: {} certificates: {proved} proved, {refuted} refuted, {unknown} unknown", reports.len()));
        }
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (proved, refuted, unknown) = sums;
    if a.json {
        let out = if tree {
            serde_json::json!({"path": a.path, "files": file_values, "certificates": total, "proved": proved, "refuted": refuted, "unknown": unknown})
        } else {
            file_values.pop().expect("one file")
        };
        println!("{out}");
    } else if tree {
        println!("{}: {} files, {total} certificates: {proved} proved, {refuted} refuted, {unknown} unknown", a.path, parsed.len());
    }
    if proved == total {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
