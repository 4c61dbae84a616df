//! The independent certificate verifier (`src/certificate/verify.rs`):
//! certificates built by hand (there is no planner yet) from a level rest
//! start, honest ones Proved, unsafe, tampered and lying ones Refuted or
//! rejected, and the `waitr verify` command's exit codes. Every test can
//! fail: each asserts a verdict that a broken verifier would get wrong.

mod common;

use common::coordinate_descent;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;
use waitr::certificate::{Bound, BoxObstacle, Certificate, ContactRecord, IntervalBounds, SolverRecord, StartState, Timings, TrackingRecord, Verdict, Verifier, VerifyOptions, FORMAT};
use waitr::control::{Gains, TrackingBounds};
use waitr::dynamics::{eigen_bounds_cached, object_wrench, EigenBoundOptions, RneaInput};
use waitr::model::{builtin, Model};
use waitr::spatial::Float;
use waitr::trajectory::{DesiredState, PlanSettings};

fn eigen(model: &Model) -> (f64, f64) {
    let (b, _) = eigen_bounds_cached(model, None, &EigenBoundOptions::default()).unwrap();
    (b.sigma_m, b.sigma_max)
}

fn verifier(model: &Model) -> Verifier<'_> {
    let (lo, hi) = eigen(model);
    Verifier::new(model, lo, hi, VerifyOptions::default())
}

/// A rest configuration with the tray level (static contact force along the
/// normal), by coordinate descent from `[0, −0.5, 0, −1.5, 0, q6, 0]`.
fn level_q(model: &Model) -> Vec<f64> {
    let p = model.nominal_params(&Float);
    let z = vec![0.0; 7];
    let tilt = |q: &[f64]| {
        let (f, _) = object_wrench(&Float, model, &p, &RneaInput { q, qd: &z, qd_aux: None, qdd: &z, gravity: true });
        (f[0] * f[0] + f[1] * f[1]).sqrt() / f[2].max(1e-9)
    };
    let mut best = vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.0, 0.0];
    let mut bv = tilt(&best);
    for i in 0..64 {
        let mut q = best.clone();
        q[5] = -3.0 + 6.0 * i as f64 / 63.0;
        let v = tilt(&q);
        if v < bv {
            bv = v;
            best = q;
        }
    }
    let (q, v) = coordinate_descent(best, bv, 0.2, 1e-6, 4..7, |_, x| x, tilt);
    assert!(v < 1e-3, "no level start found (tilt {v})");
    q
}

fn settings() -> PlanSettings {
    PlanSettings::for_joints(7)
}

/// A certificate for `(start, k)` with every bound left out; `fill` sets them.
fn blank(model: &Model, start: &DesiredState, k: Option<Vec<f64>>, s: &PlanSettings, obstacles: Vec<BoxObstacle>) -> Certificate {
    let (lo, hi) = eigen(model);
    let tb = TrackingBounds::new(Gains::default(), lo, hi).unwrap();
    let dt = s.t_f / s.n_t as f64;
    let decision = if k.is_some() { "plan" } else { "brake" };
    let intervals = if k.is_some() {
        (0..s.n_t).map(|i| IntervalBounds { t: [i as f64 * dt, (i + 1) as f64 * dt], separation: None, slip: None, tip: None, collision: None, joint_position: None, joint_velocity: None, torque: None }).collect()
    } else {
        Vec::new()
    };
    Certificate {
        format: FORMAT.into(),
        iteration: 0,
        method: "waitr".into(),
        model: model.source.clone(),
        model_digest: model.digest(),
        planning_digest: model.planning_digest(),
        start: StartState { q: start.q.clone(), qd: start.qd.clone(), qdd: start.qdd.clone() },
        k,
        decision: decision.into(),
        t_p: s.t_p,
        t_f: s.t_f,
        n_t: s.n_t,
        eta: s.eta.clone(),
        tracking: TrackingRecord { k_r: tb.gains.k_r, v_m: tb.gains.v_m, alpha: tb.gains.alpha, sigma_m: lo, sigma_max: hi, eps: tb.eps, eps_p: tb.eps_p, eps_v: tb.eps_v },
        contact: ContactRecord { mu_s: model.contact.mu_s.lo(), patch_radius: model.contact.patch_radius.lo(), normal_margin: 0.01 },
        obstacles,
        intervals,
        solver: SolverRecord { name: "hand".into(), status: "test".into(), iterations: 0 },
        timings: Timings { reach: 0.0, optimise: 0.0, total: 0.0 },
        digest: String::new(),
    }
}

/// Record honest bounds: the verifier's own sound bounds (what a sound
/// planner may claim; the verifier never compares claims with its own).
fn fill(v: &Verifier<'_>, mut c: Certificate) -> Certificate {
    let r = v.bound_plan(&c);
    assert!(r.checks.is_empty(), "inputs rejected: {:?}", r.checks);
    for (ib, b) in c.intervals.iter_mut().zip(&r.own_bounds) {
        let some = |x: f64| x.is_finite().then(|| Bound::new(x));
        ib.separation = some(b[0]);
        ib.slip = some(b[1]);
        ib.tip = some(b[2]);
        ib.collision = some(b[3]);
        ib.joint_position = some(b[4]);
        ib.joint_velocity = some(b[5]);
        ib.torque = some(b[6]);
    }
    c.seal()
}

fn benign_k() -> Vec<f64> {
    vec![0.3, 0.0, 0.3, 0.0, 0.3, 0.0, 0.0]
}

#[allow(dead_code)]
fn family<'a>(r: &'a waitr::certificate::CertificateReport, name: &str) -> &'a waitr::certificate::FamilyReport {
    &r.families.iter().find(|(n, _)| n == name).unwrap().1
}

fn print_report(label: &str, r: &waitr::certificate::CertificateReport) {
    use std::io::Write;
    let mut e = std::io::stderr();
    let _ = writeln!(e, "verify {label}: {} in {:.3} s ({} cells){}", r.verdict, r.seconds, r.cells, r.failure().map(|f| format!(" — {f}")).unwrap_or_default());
    for (n, f) in &r.families {
        if f.required {
            let _ = writeln!(e, "    {n:15} {:8} own bound {:>12.4e}  sampled {:>12.4e}  claimed {:>12.4e}", f.verdict.to_string(), f.bound.unwrap_or(f64::NAN), f.sampled.unwrap_or(f64::NAN), f.claimed.unwrap_or(f64::NAN));
        }
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("waitr-verify-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_jsonl(dir: &PathBuf, certs: &[Certificate]) -> PathBuf {
    let p = dir.join("certificates.jsonl");
    let text: String = certs.iter().map(|c| c.to_line() + "\n").collect();
    std::fs::write(&p, text).unwrap();
    p
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_waitr")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn verify_benign_plan_proved_and_cli_exit_0() {
    let model = builtin();
    let v = verifier(&model);
    let start = DesiredState::at_rest(level_q(&model));
    let cert = fill(&v, blank(&model, &start, Some(benign_k()), &settings(), Vec::new()));
    let t0 = Instant::now();
    let r = v.verify_all(std::slice::from_ref(&cert)).remove(0);
    let dt = t0.elapsed().as_secs_f64();
    print_report("benign", &r);
    eprintln!("verify benign: {dt:.3} s per certificate");
    assert_eq!(r.verdict, Verdict::Proved, "{:?}", r.failure());
    // Every required family was decided by the verifier's own bound.
    for (n, f) in &r.families {
        if n != "collision" {
            assert!(f.bound.unwrap() <= 0.0 && f.sampled.unwrap() <= f.bound.unwrap(), "{n}: bound {:?} sampled {:?}", f.bound, f.sampled);
        }
    }
    let dir = tmp("benign");
    write_jsonl(&dir, &[cert]);
    let (code, out, err) = cli(&["verify", dir.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "stdout {out} stderr {err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["proved"], 1);
    assert_eq!(doc["certificates"][0]["verdict"], "Proved");
    assert!(doc["certificates"][0]["families"]["slip"]["bound"].as_f64().unwrap() <= 0.0);
    let (code, out, _) = cli(&["verify", dir.join("certificates.jsonl").to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(out.contains("0: Proved") && out.contains("1 proved, 0 refuted, 0 unknown"), "{out}");
}

