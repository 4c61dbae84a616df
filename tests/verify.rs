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
        solver: SolverRecord { name: "hand".into(), status: "test".into(), iterations: 0, restarts: 0 },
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


/// A level start, the benign plan and its honest certificate (shared setup).
fn benign(model: &Model, v: &Verifier<'_>, obstacles: Vec<BoxObstacle>) -> (DesiredState, Certificate) {
    let start = DesiredState::at_rest(level_q(model));
    let c = fill(v, blank(model, &start, Some(benign_k()), &settings(), obstacles));
    (start, c)
}

fn verify_one(v: &Verifier<'_>, c: &Certificate, label: &str) -> waitr::certificate::CertificateReport {
    let r = v.verify_all(std::slice::from_ref(c)).remove(0);
    print_report(label, &r);
    r
}

#[test]
fn verify_interval_plan_encloses_float_plan() {
    use waitr::interval::Interval;
    use waitr::trajectory::{enclose_plan_interval, Plan};
    let mut r = common::rng(7);
    use rand::Rng;
    let mut checked = 0;
    for _ in 0..50 {
        let start = DesiredState { q: (0..7).map(|_| r.gen_range(-2.0..2.0)).collect(), qd: (0..7).map(|_| r.gen_range(-1.0..1.0)).collect(), qdd: (0..7).map(|_| r.gen_range(-2.0..2.0)).collect() };
        let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
        let plan = Plan::new(start, k, &settings());
        let i = r.gen_range(0..128usize);
        let s = Interval::new(i as f64, (i + 1) as f64).unwrap() / Interval::point(128.0);
        let e = enclose_plan_interval(&plan, s);
        for _ in 0..20 {
            let t = r.gen_range(s.lo()..=s.hi()) * plan.t_f;
            let (q, qd, qdd) = plan.eval(t);
            for j in 0..7 {
                // Float evaluation error is far below 1e-12 here.
                let inside = |iv: Interval, x: f64| iv.lo() - 1e-12 <= x && x <= iv.hi() + 1e-12;
                assert!(inside(e.q[j], q[j]) && inside(e.qd[j], qd[j]) && inside(e.qdd[j], qdd[j]), "t = {t}, joint {j}");
                // And the enclosure is tight on a 1/128 interval.
                assert!(e.q[j].width() < 0.5 && e.qdd[j].width() < 5.0);
                checked += 1;
            }
        }
    }
    eprintln!("verify interval plan: {checked} samples checked, 0 escapes");
    assert!(checked >= 7000);
}

#[test]
fn verify_unsafe_plans_refuted() {
    let model = builtin();
    let v = verifier(&model);
    let q = level_q(&model);
    // A fast plan (η = 1.5 rad, k = 1 everywhere) whose certificate claims
    // it is safe with a small margin on every family.
    let mut s = settings();
    s.eta = vec![1.5; 7];
    let mut c = blank(&model, &DesiredState::at_rest(q.clone()), Some(vec![1.0; 7]), &s, Vec::new());
    for ib in &mut c.intervals {
        for b in [&mut ib.separation, &mut ib.slip, &mut ib.tip, &mut ib.joint_position, &mut ib.joint_velocity, &mut ib.torque] {
            *b = Some(Bound::new(-1e-3));
        }
    }
    let r = verify_one(&v, &c.seal(), "fast plan");
    assert_eq!(r.verdict, Verdict::Refuted);
    let sampled_refuted = r.families.iter().filter(|(_, f)| f.verdict == Verdict::Refuted && f.reason.as_deref().is_some_and(|x| x.contains("sampled"))).count();
    assert!(sampled_refuted >= 2, "{:?}", r.failure());
    assert!(family(&r, "slip").sampled.unwrap() > 0.0 && family(&r, "joint_velocity").sampled.unwrap() > 0.0);

    // A tilted rest start (the tray at 45°): the object slips while holding
    // still; the certificate records the verifier's own (positive) bounds.
    let mut tilted = q.clone();
    tilted[5] += 0.8;
    let c = fill(&v, blank(&model, &DesiredState::at_rest(tilted), Some(vec![0.0; 7]), &settings(), Vec::new()));
    let r = verify_one(&v, &c, "tilted start");
    assert_eq!(r.verdict, Verdict::Refuted);
    assert_eq!(family(&r, "slip").verdict, Verdict::Refuted);
    assert!(family(&r, "slip").sampled.unwrap() > 0.0);
}

#[test]
fn verify_tampered_certificates() {
    let model = builtin();
    let v = verifier(&model);
    let (_, c) = benign(&model, &v, Vec::new());
    // k changed and re-sealed: the digest matches, but the recorded bounds
    // (tight on the velocity family) are now below the plan's true values.
    let mut t = c.clone();
    t.k = Some(vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
    let r = verify_one(&v, &t.seal(), "k changed, resealed");
    assert_eq!(r.verdict, Verdict::Refuted);
    assert!(family(&r, "joint_velocity").reason.as_deref().unwrap().contains("exceeds the claimed bound"));
    // k changed without re-sealing: rejected by the parser (exit 2).
    let mut t = c.clone();
    t.k = Some(vec![1.0; 7]);
    let line = t.to_line();
    let err = Certificate::parse_jsonl(&(line + "\n"), "x.jsonl").unwrap_err();
    assert!(err.message().contains("x.jsonl:1") && err.message().contains("digest"), "{}", err.message());
    let dir = tmp("unsealed");
    let p = dir.join("certificates.jsonl");
    std::fs::write(&p, t.to_line() + "\n").unwrap();
    let (code, _, e) = cli(&["verify", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(e.starts_with("error: ") && e.contains("certificates.jsonl:1") && e.lines().count() == 1, "{e}");
    // k outside [-1, 1] (re-sealed): refuted by the input checks.
    let mut t = c.clone();
    t.k = Some(vec![1.5; 7]);
    assert_eq!(verify_one(&v, &t.seal(), "k out of range").verdict, Verdict::Refuted);
    // A smaller tracking bound than the controller gives.
    let mut t = c.clone();
    t.tracking.eps_p *= 0.5;
    let r = verify_one(&v, &t.seal(), "eps_p halved");
    assert_eq!(r.verdict, Verdict::Refuted);
    assert!(r.checks.iter().any(|x| x.contains("eps_p")));
    // A larger friction coefficient than the model's lower end.
    let mut t = c.clone();
    t.contact.mu_s = 0.9;
    assert_eq!(verify_one(&v, &t.seal(), "mu raised").verdict, Verdict::Refuted);
    // Absurd but finite inputs: no panic, never Proved.
    let mut t = c.clone();
    t.start.q[1] = 1e300;
    t.start.qd[2] = -1e300;
    assert_ne!(verify_one(&v, &t.seal(), "absurd start").verdict, Verdict::Proved);
    let mut t = c.clone();
    t.t_f = 1e-300;
    assert_ne!(verify_one(&v, &t.seal(), "absurd t_f").verdict, Verdict::Proved);
    // Interval times shifted.
    let mut t = c.clone();
    t.intervals[3].t[1] += 1e-3;
    assert_eq!(verify_one(&v, &t.seal(), "t shifted").verdict, Verdict::Refuted);
}

#[test]
fn verify_lowered_bounds_refuted() {
    let model = builtin();
    let v = verifier(&model);
    let (_, c) = benign(&model, &v, Vec::new());
    for (name, lower) in [("slip", 0usize), ("tip", 1), ("separation", 2), ("torque", 3)] {
        let mut t = c.clone();
        for ib in &mut t.intervals {
            let b = [&mut ib.slip, &mut ib.tip, &mut ib.separation, &mut ib.torque][lower].as_mut().unwrap();
            // Twice as far from violation as the claim was: below the true value.
            *b = Bound::new(b.upper * 2.0);
        }
        let r = verify_one(&v, &t.seal(), &format!("{name} lowered"));
        assert_eq!(r.verdict, Verdict::Refuted, "{name}");
        assert_eq!(family(&r, name).verdict, Verdict::Refuted, "{name}");
    }
    // A single interval's bound lowered below its sampled value.
    let mut t = c.clone();
    let s = t.intervals[40].slip.unwrap().upper;
    t.intervals[40].slip = Some(Bound::new(s - 1.0));
    let r = verify_one(&v, &t.seal(), "one slip bound lowered");
    assert_eq!(family(&r, "slip").verdict, Verdict::Refuted);
    assert_eq!(family(&r, "slip").first_interval, Some(40));
}

#[test]
fn verify_changed_parameter_box_refuted() {
    // A certificate made for a model with narrower uncertainty (±1 %): its
    // bounds are honest for that model but not for the built-in ±3 %.
    let builtin_model = builtin();
    let narrow = builtin_model.with_relative_uncertainty(0.01).unwrap();
    let vn = verifier(&narrow);
    let (_, c) = benign(&narrow, &vn, Vec::new());
    assert_eq!(verify_one(&vn, &c, "narrow model, own verifier").verdict, Verdict::Proved);
    let v = verifier(&builtin_model);
    let r = verify_one(&v, &c, "narrow certificate, builtin model");
    assert_eq!(r.verdict, Verdict::Refuted);
    assert!(r.checks.iter().any(|x| x.contains("model_digest")), "{:?}", r.checks);
    // The same certificate with the builtin digests forged in: the model
    // check passes, the bounds are re-proved over the wider box.
    let mut forged = c.clone();
    forged.model_digest = builtin_model.digest();
    let (lo, hi) = eigen(&builtin_model);
    (forged.tracking.sigma_m, forged.tracking.sigma_max) = (lo, hi);
    let r = verify_one(&v, &forged.seal(), "narrow certificate, forged digest");
    assert!(r.checks.is_empty(), "only the bounds may refute it now: {:?}", r.checks);
}

#[test]
fn verify_bad_files_exit_2() {
    let model = builtin();
    let v = verifier(&model);
    let (_, c) = benign(&model, &v, Vec::new());
    let dir = tmp("bad");
    let good = c.to_line() + "\n";
    let cases: [(&str, String, &str); 4] = [
        ("truncated.jsonl", format!("{good}{}", &good[..good.len() / 2]), "truncated.jsonl:2: truncated"),
        ("empty.jsonl", String::new(), "empty file"),
        ("invalid.jsonl", format!("{good}{{not json\n"), "invalid.jsonl:2: invalid certificate"),
        ("cut.jsonl", good[..good.len() - 1].to_string(), "cut.jsonl:1: truncated"),
    ];
    for (name, text, expect) in cases {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let (code, out, err) = cli(&["verify", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {out}");
        assert!(err.starts_with("error: ") && err.contains(expect) && err.trim_end().lines().count() == 1, "{name}: {err}");
    }
    let (code, _, err) = cli(&["verify", dir.join("missing.jsonl").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("missing.jsonl") && err.contains("cannot read"), "{err}");
}

/// The built-in model with only the collision boxes on frames the model
/// keeps (its gripper and tray boxes sit on merged fixed links).
fn placeable(model: &Model) -> Model {
    let mut m = model.clone();
    let mut names = vec![m.base_link.clone()];
    names.extend(m.joints.iter().map(|j| j.body_name.clone()));
    names.extend(m.object.iter().map(|o| o.link_name.clone()));
    m.collision_boxes.retain(|b| names.contains(&b.link));
    m
}

#[test]
fn verify_collision() {
    let model = placeable(&builtin());
    let v = verifier(&model);
    let q = level_q(&model);
    let frames = waitr::dynamics::frame_poses(&model, &q);
    let wrist = frames.iter().find(|f| f.link == "spherical_wrist_2_link").unwrap().p;
    // An obstacle on the arm: refuted by a sampled configuration.
    let on_arm = BoxObstacle::axis_aligned(wrist, [0.05, 0.05, 0.05]);
    let c = fill(&v, blank(&model, &DesiredState::at_rest(q.clone()), Some(benign_k()), &settings(), vec![on_arm]));
    let r = verify_one(&v, &c, "obstacle on the arm");
    assert_eq!(r.verdict, Verdict::Refuted);
    assert_eq!(family(&r, "collision").verdict, Verdict::Refuted);
    // Far away (and rotated): proved apart.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let far = BoxObstacle { center: [1.2, -0.9, 0.4], half_extents: [0.2, 0.1, 0.3], rotation: [[s, -s, 0.0], [s, s, 0.0], [0.0, 0.0, 1.0]] };
    let (_, c) = benign(&model, &v, vec![far.clone()]);
    let r = verify_one(&v, &c, "obstacle far away");
    assert_eq!(r.verdict, Verdict::Proved, "{:?}", r.failure());
    // Close but clear: 8 cm beyond the arm's largest x at the start.
    let max_x = model
        .collision_boxes
        .iter()
        .filter_map(|b| {
            let f = frames.iter().find(|f| f.link == b.link)?;
            let c = waitr::spatial::mat_vec(&f.r, &b.center);
            Some(f.p[0] + c[0] + (0..3).map(|k| (f.r[0][k] * b.half_extents[k]).abs()).sum::<f64>())
        })
        .fold(f64::NEG_INFINITY, f64::max);
    let near = BoxObstacle::axis_aligned([max_x + 0.08 + 0.1, wrist[1], wrist[2]], [0.1, 0.1, 0.1]);
    let (_, c) = benign(&model, &v, vec![near]);
    let r = verify_one(&v, &c, "obstacle 8 cm away");
    assert!(r.verdict != Verdict::Refuted, "{:?}", r.failure());
    // The built-in model itself: its gripper and tray boxes (on links merged
    // into the bracelet) are placed in the bracelet's frame, so a far obstacle
    // is proved apart from all of them.
    let full = builtin();
    assert!(full.collision_boxes.iter().all(|b| frames_of(&full, &q).iter().any(|f| f.link == b.link)), "every collision box has a frame");
    let vf = verifier(&full);
    let (_, c) = benign(&full, &vf, vec![far]);
    let r = verify_one(&vf, &c, "builtin, obstacle far away");
    assert_eq!(family(&r, "collision").verdict, Verdict::Proved, "{:?}", family(&r, "collision").reason);
}

fn frames_of(model: &Model, q: &[f64]) -> Vec<waitr::dynamics::FramePose> {
    waitr::dynamics::frame_poses(model, q)
}

#[test]
fn verify_brakes_chains_and_methods() {
    let model = builtin();
    let v = verifier(&model);
    let (start, c0) = benign(&model, &v, Vec::new());
    // Plan, brake (continues it), then a plan from the first plan's state at 2 t_p.
    let plan0 = waitr::trajectory::Plan::new(start.clone(), benign_k(), &settings());
    let mut brake = blank(&model, &start, None, &settings(), Vec::new());
    brake.iteration = 1;
    let (q, qd, qdd) = plan0.eval(2.0 * settings().t_p);
    let mut c2 = fill(&v, blank(&model, &DesiredState { q, qd, qdd }, Some(vec![0.0; 7]), &settings(), Vec::new()));
    c2.iteration = 2;
    let c2 = c2.seal();
    let rs = v.verify_all(&[c0.clone(), brake.clone().seal(), c2.clone()]);
    for r in &rs {
        print_report(&format!("chain {}", r.iteration), r);
    }
    assert!(rs.iter().all(|r| r.verdict == Verdict::Proved), "{:?}", rs.iter().map(|r| r.failure()).collect::<Vec<_>>());
    assert_eq!(rs[1].continues, Some(0));
    // Without the brake, the third certificate's start is wrong (it is the
    // state at 2 t_p, not t_p): refuted by the chain check.
    let rs = v.verify_all(&[c0.clone(), c2.clone()]);
    assert_eq!(rs[1].verdict, Verdict::Refuted);
    assert!(rs[1].checks.iter().any(|x| x.contains("start")), "{:?}", rs[1].checks);
    // A brake continuing a refuted plan is refuted.
    let mut bad = c0.clone();
    bad.intervals[0].slip = Some(Bound::new(-1e3));
    let rs = v.verify_all(&[bad.seal(), brake.clone().seal()]);
    assert_eq!(rs[1].verdict, Verdict::Refuted);
    // A brake as the first iteration: at rest it holds still (proved); moving, nothing is in force.
    let rs = v.verify_all(&[brake.clone().seal()]);
    assert_eq!(rs[0].verdict, Verdict::Proved, "{:?}", rs[0].failure());
    let mut moving = brake.clone();
    moving.start.qd[0] = 0.1;
    assert_eq!(v.verify_all(&[moving.seal()])[0].verdict, Verdict::Refuted);
    // ARMOUR certificates need no contact bounds; WAITR ones do.
    let mut armour = c0.clone();
    armour.method = "armour".into();
    for ib in &mut armour.intervals {
        ib.separation = None;
        ib.slip = None;
        ib.tip = None;
    }
    assert_eq!(verify_one(&v, &armour.clone().seal(), "armour").verdict, Verdict::Proved);
    armour.method = "waitr".into();
    let r = verify_one(&v, &armour.seal(), "waitr without contact bounds");
    assert_eq!(r.verdict, Verdict::Refuted);
    // The CLI over the whole chain: exit 0; with a refuted certificate: exit 1.
    let dir = tmp("chain");
    write_jsonl(&dir, &[c0.clone(), brake.clone().seal(), c2.clone()]);
    let (code, out, _) = cli(&["verify", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    let dir = tmp("chain-bad");
    write_jsonl(&dir, &[c0, c2]);
    let (code, out, _) = cli(&["verify", dir.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1, "{out}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((doc["proved"].as_u64(), doc["refuted"].as_u64()), (Some(1), Some(1)));
}

/// Forbidden imports of the verifier (layering: the set code must not be
/// able to prove itself right). Comments are skipped.
fn layering_violations(source: &str) -> Vec<String> {
    const FORBIDDEN: [&str; 7] = ["crate::pz", "crate::reach", "crate::constraints", "crate::planner", "enclose_interval", "Pzs", "waitr::"];
    source
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .flat_map(|code| FORBIDDEN.iter().filter(move |f| code.contains(*f)).map(move |f| format!("{f} in: {}", code.trim())))
        .collect()
}

#[test]
fn verify_layering() {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/certificate/verify.rs")).unwrap();
    let bad = layering_violations(&src);
    assert!(bad.is_empty(), "verify.rs imports set code: {bad:?}");
    // Its only `use`s are the allowed modules (and, in its unit tests, its own items).
    let allowed = ["super::*;", "super::format", "rayon::", "crate::interval", "crate::model", "crate::dynamics", "crate::trajectory", "crate::control", "crate::spatial", "crate::error", "std::"];
    for l in src.lines().filter(|l| l.trim_start().starts_with("use ")) {
        let path = l.trim_start().trim_start_matches("use ");
        assert!(allowed.iter().any(|a| path.starts_with(a)), "verify.rs: {l}");
    }
    // The dual algebra it uses for the mean-value form imports only the
    // spatial trait and the interval type: no PZ or set code.
    let dual = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/spatial/interval_dual.rs")).unwrap();
    assert!(layering_violations(&dual).is_empty() && !dual.contains("pz::") && !dual.contains("Pz"));
    for l in dual.lines().filter(|l| l.trim_start().starts_with("use ")) {
        let path = l.trim_start().trim_start_matches("use ");
        assert!(["super::{Algebra, Mat3, Vec3}", "super::IDual", "crate::interval"].iter().any(|a| path.starts_with(a)), "interval_dual.rs: {l}");
    }
    // The trajectory evaluator it relies on must not build PZs either.
    let ev = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/trajectory/interval_eval.rs")).unwrap();
    assert!(layering_violations(&ev).is_empty() && !ev.contains("pz::"));
    // The check itself catches a violation (and ignores one in a comment).
    assert_eq!(layering_violations("use crate::pz::Pz;\n// crate::reach in a comment\n").len(), 1);
    assert_eq!(layering_violations("let x = crate::constraints::contact::h();").len(), 1);
}

#[test]
fn verify_benign_plan_statistics() {
    // Random plans (k ∈ [−1, 1]^7, η = π/72) from the level start, at rest
    // and moving slowly: how often the verifier proves them, and how long
    // one certificate takes. None may be refuted (they are safe: a
    // refutation here would be a false one).
    use rand::Rng;
    let model = builtin();
    let v = verifier(&model);
    let q = level_q(&model);
    let mut r = common::rng(11);
    let (mut proved, mut unknown, mut refuted, mut seconds, mut cells) = (0, 0, 0, 0.0, 0);
    let n = 24;
    for i in 0..n {
        let moving = i % 2 == 1;
        let start = DesiredState {
            q: q.clone(),
            qd: (0..7).map(|_| if moving { r.gen_range(-0.05..0.05) } else { 0.0 }).collect(),
            qdd: (0..7).map(|_| if moving { r.gen_range(-0.1..0.1) } else { 0.0 }).collect(),
        };
        let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
        let c = blank(&model, &start, Some(k), &settings(), Vec::new());
        let rep = v.bound_plan(&c);
        seconds += rep.seconds;
        cells += rep.cells;
        match rep.verdict {
            Verdict::Proved => proved += 1,
            Verdict::Unknown => {
                unknown += 1;
                eprintln!("verify statistics: plan {i} unknown: {:?}", rep.failure());
            }
            Verdict::Refuted => {
                refuted += 1;
                eprintln!("verify statistics: plan {i} refuted: {:?}", rep.failure());
            }
        }
    }
    eprintln!("verify statistics: {n} benign plans: {proved} proved, {unknown} unknown, {refuted} refuted; {:.3} s and {} cells per certificate", seconds / n as f64, cells / n);
    assert_eq!(refuted, 0);
    assert!(proved >= n / 2, "only {proved} of {n} benign plans proved");
    // Harder plans (η = π/24, starts moving at up to 0.3 rad/s, 0.5 rad/s²),
    // not known to be safe: counts reported (these need the tracking-error
    // box bisected, not only time), bounds checked against samples.
    let mut counts = [0usize; 3];
    let (mut seconds, mut cells) = (0.0, 0);
    let mut s = settings();
    s.eta = vec![std::f64::consts::PI / 24.0; 7];
    let m = 8;
    for _ in 0..m {
        let start = DesiredState { q: q.clone(), qd: (0..7).map(|_| r.gen_range(-0.3..0.3)).collect(), qdd: (0..7).map(|_| r.gen_range(-0.5..0.5)).collect() };
        let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
        let rep = v.bound_plan(&blank(&model, &start, Some(k), &s, Vec::new()));
        // The bisected bounds (time and tracking-error box) still cover the
        // verifier's own float samples of the claim's domain.
        for (name, f) in rep.families.iter().filter(|(n, f)| f.required && n != "collision") {
            assert!(f.sampled.unwrap() <= f.bound.unwrap(), "{name}: sampled {:?} above the bound {:?}", f.sampled, f.bound);
        }
        counts[rep.verdict as usize] += 1;
        seconds += rep.seconds;
        cells += rep.cells;
    }
    eprintln!("verify statistics: {m} harder plans: {} proved, {} unknown, {} refuted; {:.3} s and {} cells per certificate", counts[0], counts[1], counts[2], seconds / m as f64, cells / m);
}

/// Level the tray by coordinate descent on wrist joints 5 and 6 (as the
/// planner tests do).
fn level_from(model: &Model, q: Vec<f64>) -> Vec<f64> {
    let p = model.nominal_params(&Float);
    let z = vec![0.0; 7];
    let tilt = |q: &[f64]| {
        let (f, _) = object_wrench(&Float, model, &p, &RneaInput { q, qd: &z, qd_aux: None, qdd: &z, gravity: true });
        (f[0] * f[0] + f[1] * f[1]).sqrt() / f[2].max(1e-9)
    };
    let v = tilt(&q);
    coordinate_descent(q, v, 0.2, 1e-7, 4..6, |_, x| x, tilt).0
}

#[test]
fn verify_planner_certificates() {
    // The planner's own certificates of a short free-space trial, verified
    // independently (and through the CLI): all proved, chain included.
    use waitr::planner::{run_trial, Method, NominalExecutor, Planner, PlannerSettings, TrialSettings};
    let model = builtin();
    let (lo, hi) = eigen(&model);
    let tb = TrackingBounds::new(Gains::default(), lo, hi).unwrap();
    let mut s = PlannerSettings::for_model(&model, Method::Waitr);
    s.time_limit = Some(std::time::Duration::from_secs(30));
    let p = Planner::new(&model, tb, s, Vec::new());
    let start = level_from(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let goal = level_from(&model, vec![0.25, -0.35, 0.1, -1.35, 0.0, 0.5, 0.0]);
    let mut hlp = waitr::planner::hlp::StraightLine::new(&model, 0.1);
    let rec = run_trial(&p, &start, &goal, &mut hlp, &mut NominalExecutor::default(), &TrialSettings { max_iterations: 4, ..TrialSettings::default() }).unwrap();
    let v = verifier(&model);
    let reports = v.verify_all(&rec.certificates);
    for r in &reports {
        print_report(&format!("planner iteration {}", r.iteration), r);
    }
    let mean = reports.iter().map(|r| r.seconds).sum::<f64>() / reports.len() as f64;
    eprintln!("verify planner certificates: {} certificates, {:.3} s each", reports.len(), mean);
    assert!(!reports.is_empty());
    assert!(reports.iter().all(|r| r.verdict == Verdict::Proved), "{:?}", reports.iter().map(|r| r.failure()).collect::<Vec<_>>());
    // The plans were bounded in parallel: each report is what verifying its
    // certificate alone gives (verdict, every family's bounds and reasons).
    let mut plans = 0;
    for (c, r) in rec.certificates.iter().zip(&reports) {
        if c.decision == "plan" {
            let alone = v.verify_plan(c);
            assert_eq!(alone.verdict, r.verdict);
            assert_eq!(serde_json::to_value(&alone.families).unwrap(), serde_json::to_value(&r.families).unwrap(), "iteration {}", r.iteration);
            plans += 1;
        }
    }
    assert!(plans >= 2, "{plans} plans compared");
    let dir = tmp("planner");
    write_jsonl(&dir, &rec.certificates);
    let (code, out, err) = cli(&["verify", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn verify_directory_tree() {
    // An experiment-like tree: every certificates.jsonl below the directory
    // is verified, with a total; any bad file stops it before any result.
    let model = builtin();
    let v = verifier(&model);
    let (_, c) = benign(&model, &v, Vec::new());
    let root = tmp("tree");
    let _ = std::fs::remove_dir_all(&root);
    for sub in ["trials/waitr-gb/0000", "trials/waitr-sl/0001"] {
        let d = root.join(sub);
        std::fs::create_dir_all(&d).unwrap();
        write_jsonl(&d, std::slice::from_ref(&c));
    }
    std::fs::write(root.join("results.json"), "{}").unwrap();
    // A link back to the root is not followed (the search would never end).
    #[cfg(unix)]
    std::os::unix::fs::symlink(&root, root.join("trials/loop")).unwrap();
    let path = root.to_str().unwrap();
    let (code, out, err) = cli(&["verify", path]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("waitr-gb/0000/certificates.jsonl: 1 certificates: 1 proved") && out.contains("waitr-sl/0001/certificates.jsonl: 1 certificates: 1 proved"), "{out}");
    assert!(out.trim_end().ends_with("2 files, 2 certificates: 2 proved, 0 refuted, 0 unknown"), "{out}");
    let (code, out, _) = cli(&["verify", path, "--json"]);
    assert_eq!(code, 0);
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((doc["files"].as_array().unwrap().len(), doc["certificates"].as_u64(), doc["proved"].as_u64()), (2, Some(2), Some(2)));
    assert_eq!(doc["files"][0]["certificates"][0]["verdict"], "Proved");
    // A tampered trial: the tree is not proved, and the file is named.
    let mut t = c.clone();
    t.k = Some(vec![1.0; 7]);
    let bad = root.join("trials/armour-gb/0002");
    std::fs::create_dir_all(&bad).unwrap();
    write_jsonl(&bad, &[t.seal()]);
    let (code, out, _) = cli(&["verify", path]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("armour-gb/0002/certificates.jsonl: 1 certificates: 0 proved, 1 refuted") && out.contains("3 files, 3 certificates: 2 proved, 1 refuted"), "{out}");
    // A truncated file anywhere: exit 2, one error line naming it, no results.
    let cut = root.join("trials/waitr-sl/0003");
    std::fs::create_dir_all(&cut).unwrap();
    let line = c.to_line();
    std::fs::write(cut.join("certificates.jsonl"), &line[..line.len() / 2]).unwrap();
    let (code, out, err) = cli(&["verify", path]);
    assert_eq!(code, 2, "{out}");
    assert!(out.is_empty() && err.starts_with("error: ") && err.contains("0003/certificates.jsonl:1") && err.trim_end().lines().count() == 1, "{out}{err}");
    // A directory with no certificates at all.
    let empty = tmp("tree-empty");
    let (code, _, err) = cli(&["verify", empty.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("no certificates.jsonl") && err.trim_end().lines().count() == 1, "{err}");
}

/// A random state box of the size the verifier meets: centre `q` near a
/// level configuration (or anywhere), radii up to `scale` times the tracking
/// bounds (`ε_p`, `ε_v`, and `K_r ε_v` for the acceleration).
fn random_box(r: &mut impl rand::Rng, q0: &[f64], tb: &TrackingBounds, scale: f64) -> [Vec<waitr::interval::Interval>; 3] {
    use waitr::interval::Interval;
    let iv = |c: f64, rad: f64| Interval::new(c - rad, c + rad).unwrap();
    let q = q0.iter().map(|&x| iv(x + r.gen_range(-0.3..0.3), r.gen_range(0.0..scale) * tb.eps_p)).collect();
    let qd = (0..q0.len()).map(|_| iv(r.gen_range(-0.5..0.5), r.gen_range(0.0..scale) * tb.eps_v)).collect();
    let qdd = (0..q0.len()).map(|_| iv(r.gen_range(-1.0..1.0), r.gen_range(0.0..scale) * tb.gains.k_r * tb.eps_v)).collect();
    [q, qd, qdd]
}

fn point_in(r: &mut impl rand::Rng, b: &[waitr::interval::Interval]) -> Vec<f64> {
    b.iter().map(|x| if x.lo() < x.hi() { r.gen_range(x.lo()..=x.hi()) } else { x.lo() }).collect()
}

#[test]
fn verify_dual_wrench_encloses_values_and_derivatives() {
    // The interval dual algebra through the RNEA's object wrench: over random
    // state boxes (with the model's parameter box), the value enclosures
    // contain the float wrench at sampled points and sampled true parameters,
    // and the partial-derivative enclosures contain finite-difference
    // quotients between two points of the box (by the mean value theorem a
    // quotient equals the derivative at a point between them, inside the box).
    use rand::Rng;
    use waitr::spatial::{IDual, IntervalDuals};
    let model = builtin();
    let (lo, hi) = eigen(&model);
    let tb = TrackingBounds::new(Gains::default(), lo, hi).unwrap();
    let q0 = level_q(&model);
    let pbox = model.interval_params(&IntervalDuals);
    let mut r = common::rng(23);
    let (mut values, mut partials) = (0usize, 0usize);
    for case in 0..40 {
        let scale = if case % 2 == 0 { 1.0 } else { 20.0 };
        let [q, qd, qdd] = random_box(&mut r, &q0, &tb, scale);
        let seed = |b: &[waitr::interval::Interval], k: usize| -> Vec<IDual> { b.iter().enumerate().map(|(j, &x)| IDual::var(x, 3 * j + k)).collect() };
        let (dq, dqd, dqdd) = (seed(&q, 0), seed(&qd, 1), seed(&qdd, 2));
        let (f, mo) = object_wrench(&IntervalDuals, &model, &pbox, &RneaInput { q: &dq, qd: &dqd, qd_aux: None, qdd: &dqdd, gravity: true });
        let w: Vec<&IDual> = f.iter().chain(mo.iter()).collect();
        for _ in 0..8 {
            let vertex = r.gen_bool(0.5);
            let truth = Model::params_from(&Float, &common::sample_true(&model, &mut r, vertex));
            let eval = |x: &[Vec<f64>; 3]| -> [f64; 6] {
                let (f, mo) = object_wrench(&Float, &model, &truth, &RneaInput { q: &x[0], qd: &x[1], qd_aux: None, qdd: &x[2], gravity: true });
                [f[0], f[1], f[2], mo[0], mo[1], mo[2]]
            };
            let x = [point_in(&mut r, &q), point_in(&mut r, &qd), point_in(&mut r, &qdd)];
            let v = eval(&x);
            for c in 0..6 {
                assert!(w[c].value().contains(v[c]), "case {case}: component {c} value {} outside {}", v[c], w[c].value());
                values += 1;
            }
            // A second point differing in one variable, still in the box.
            let var = r.gen_range(0..21);
            let (j, k) = (var / 3, var % 3);
            let b = [&q, &qd, &qdd][k][j];
            let h = 1e-4 * b.width().max(1e-6);
            if x[k][j] + h > b.hi() {
                continue;
            }
            let mut y = x.clone();
            y[k][j] += h;
            let step = y[k][j] - x[k][j];
            let u = eval(&y);
            for c in 0..6 {
                let fd = (u[c] - v[c]) / step;
                let p = w[c].partial(var);
                let tol = 1e-9 * (1.0 + v[c].abs()) / step;
                assert!(p.lo() - tol <= fd && fd <= p.hi() + tol, "case {case}: ∂w{c}/∂u{var}: quotient {fd} outside {p}");
                partials += 1;
            }
        }
    }
    // The verifier relies on the wrench being affine in q̈: its q̈-partials,
    // enclosed with q̈ held at the box centre, contain the quotient between
    // any two accelerations of the box (not only nearby ones).
    let mut affine = 0usize;
    for case in 0..20 {
        let [q, qd, qdd] = random_box(&mut r, &q0, &tb, 4.0);
        let c: Vec<f64> = qdd.iter().map(|x| x.mid()).collect();
        let dq: Vec<IDual> = q.iter().enumerate().map(|(j, &x)| IDual::var(x, 3 * j)).collect();
        let dqd: Vec<IDual> = qd.iter().enumerate().map(|(j, &x)| IDual::var(x, 3 * j + 1)).collect();
        let dqdd: Vec<IDual> = c.iter().enumerate().map(|(j, &x)| IDual::var(waitr::interval::Interval::point(x), 3 * j + 2)).collect();
        let (f, mo) = object_wrench(&IntervalDuals, &model, &pbox, &RneaInput { q: &dq, qd: &dqd, qd_aux: None, qdd: &dqdd, gravity: true });
        let w: Vec<&IDual> = f.iter().chain(mo.iter()).collect();
        let truth = Model::params_from(&Float, &common::sample_true(&model, &mut r, false));
        let (xq, xqd) = (point_in(&mut r, &q), point_in(&mut r, &qd));
        let j = case % 7;
        let (a1, a2) = (qdd[j].lo(), qdd[j].hi());
        if a2 - a1 < 1e-3 {
            continue;
        }
        let eval = |aj: f64| -> [f64; 6] {
            let mut x = c.clone();
            x[j] = aj;
            let (f, mo) = object_wrench(&Float, &model, &truth, &RneaInput { q: &xq, qd: &xqd, qd_aux: None, qdd: &x, gravity: true });
            [f[0], f[1], f[2], mo[0], mo[1], mo[2]]
        };
        let (u, v) = (eval(a2), eval(a1));
        for k in 0..6 {
            let fd = (u[k] - v[k]) / (a2 - a1);
            let p = w[k].partial(3 * j + 2);
            let tol = 1e-9 * (1.0 + u[k].abs() + v[k].abs()) / (a2 - a1);
            assert!(p.lo() - tol <= fd && fd <= p.hi() + tol, "case {case}: ∂w{k}/∂q̈{j} = {p} misses the quotient {fd} across the box");
            affine += 1;
        }
    }
    eprintln!("verify dual wrench: {values} values, {partials} partial derivatives, {affine} acceleration quotients checked");
    assert!(values >= 40 * 8 * 6 && partials >= 500 && affine >= 60, "too few samples: {values} values, {partials} partials, {affine} quotients");
}

#[test]
fn verify_mean_value_bounds_tighter_and_sound() {
    // Per state box: the mean-value contact bounds are never above the plain
    // interval ones (the verifier takes the smaller), and never below a
    // sampled true value (float wrench at points of the box, true parameters).
    let model = builtin();
    let v = verifier(&model);
    let (lo, hi) = eigen(&model);
    let tb = TrackingBounds::new(Gains::default(), lo, hi).unwrap();
    let q0 = level_q(&model);
    let contact = (model.contact.mu_s.lo(), model.contact.patch_radius.lo(), 0.01);
    let (mu, rho, margin) = contact;
    let mut r = common::rng(29);
    let (mut samples, mut tighter) = (0usize, [0usize; 3]);
    let mut gain = [0.0f64; 3];
    let cases = 60;
    for case in 0..cases {
        let [q, qd, qdd] = random_box(&mut r, &q0, &tb, if case % 3 == 0 { 4.0 } else { 1.0 });
        let old = v.contact_bounds(contact, &q, &qd, &qdd, false);
        let new = v.contact_bounds(contact, &q, &qd, &qdd, true);
        let mut top = [f64::NEG_INFINITY; 3];
        for _ in 0..20 {
            let truth = Model::params_from(&Float, &common::sample_true(&model, &mut r, true));
            let x = [point_in(&mut r, &q), point_in(&mut r, &qd), point_in(&mut r, &qdd)];
            let (f, mo) = object_wrench(&Float, &model, &truth, &RneaInput { q: &x[0], qd: &x[1], qd_aux: None, qdd: &x[2], gravity: true });
            let vals = [margin - f[2], f[0] * f[0] + f[1] * f[1] - mu * mu * f[2] * f[2], mo[0] * mo[0] + mo[1] * mo[1] - rho * rho * f[2] * f[2]];
            for i in 0..3 {
                let tol = 1e-9 * (1.0 + f[2] * f[2]);
                assert!(vals[i] <= new[i] + tol, "case {case}, family {i}: sampled {} above the mean-value bound {}", vals[i], new[i]);
                top[i] = top[i].max(vals[i]);
                samples += 1;
            }
        }
        for i in 0..3 {
            assert!(new[i] <= old[i], "case {case}, family {i}: mean-value bound {} above the plain {}", new[i], old[i]);
            if new[i] < old[i] {
                tighter[i] += 1;
            }
            // Overestimation removed, relative to the plain bound's.
            gain[i] += ((old[i] - new[i]) / (old[i] - top[i]).max(1e-300)) / cases as f64;
        }
    }
    eprintln!("verify mean-value bounds: {samples} samples; tighter in {tighter:?} of {cases} boxes; mean share of the overestimation removed {gain:.3?}");
    assert!(samples >= cases * 60);
    // The point of the form: it tightens slip and tip in most boxes.
    assert!(tighter[1] >= cases / 2 && tighter[2] >= cases / 2, "tighter only in {tighter:?} of {cases}");
}

#[test]
fn verify_mean_value_proves_more() {
    // A planner certificate of `waitr experiment` (waitr-sl, trial 0,
    // iteration 1; tests/data/verify_moving_certificate.jsonl) that the
    // previous verifier (plain interval evaluation, time split three times
    // first; the former defaults) leaves Unknown (slip) within the same cell
    // budget, and that the mean-value form proves; neither refutes it.
    let model = builtin();
    let (lo, hi) = eigen(&model);
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/verify_moving_certificate.jsonl")).unwrap();
    let certs = Certificate::parse_jsonl(&text, "verify_moving_certificate.jsonl").unwrap();
    // The budget of the earlier defaults (8,000 cells): with twice as many
    // the plain evaluation gets there too.
    let budget = VerifyOptions { max_cells: 8_000, ..VerifyOptions::default() };
    let new = Verifier::new(&model, lo, hi, budget.clone());
    let old = Verifier::new(&model, lo, hi, VerifyOptions { mean_value: false, time_depth: 3, ..budget });
    let (a, b) = (new.verify_all(&certs), old.verify_all(&certs));
    print_report("mean-value form", &a[0]);
    print_report("plain intervals", &b[0]);
    assert_eq!(a[0].verdict, Verdict::Proved, "{:?}", a[0].failure());
    assert_eq!(b[0].verdict, Verdict::Unknown, "{:?}", b[0].failure());
    assert!(family(&a[0], "slip").bound.unwrap() < family(&b[0], "slip").bound.unwrap());
    // Every family's bound still covers the sampled true values.
    for (name, f) in a[0].families.iter().filter(|(n, f)| f.required && n != "collision") {
        assert!(f.sampled.unwrap() <= f.bound.unwrap(), "{name}: sampled {:?} above the bound {:?}", f.sampled, f.bound);
    }
}

#[test]
fn verify_error_ball_bounds_sound_and_tighter() {
    // The tracking errors and the acceleration deviation lie in 2-balls as
    // well as boxes (proofs/reach_wrench.md (b), (c)). Over random desired
    // boxes and error boxes (whole, or restricted to a half per joint, as
    // bisection cells are), the ball-aware contact bounds are never above the
    // box-only ones and never below a sampled true value: errors drawn on the
    // spheres (the worst points) and inside the balls, true parameters.
    use rand::Rng;
    use waitr::certificate::ErrorBalls;
    use waitr::interval::Interval;
    let model = builtin();
    let v = verifier(&model);
    let (lo, hi) = eigen(&model);
    let tb = TrackingBounds::new(Gains::default(), lo, hi).unwrap();
    let q0 = level_q(&model);
    let n = q0.len();
    let contact = (model.contact.mu_s.lo(), model.contact.patch_radius.lo(), 0.01);
    let (mu, rho, margin) = contact;
    let mut r = common::rng(31);
    let (mut samples, mut on_sphere, mut tighter) = (0usize, 0usize, [0usize; 3]);
    let cases = 48;
    for case in 0..cases {
        let iv = |c: f64, rad: f64| Interval::new(c - rad, c + rad).unwrap();
        let a = tb.gains.k_r * tb.eps_v * r.gen_range(1.0..4.0);
        let radius = [tb.eps_p, tb.eps_v, a];
        let desired: [Vec<Interval>; 3] = [
            q0.iter().map(|&x| iv(x + r.gen_range(-0.3..0.3), r.gen_range(0.0..0.2) * tb.eps_p)).collect(),
            (0..n).map(|_| iv(r.gen_range(-0.6..0.6), r.gen_range(0.0..0.2) * tb.eps_v)).collect(),
            (0..n).map(|_| iv(r.gen_range(-1.0..1.0), r.gen_range(0.0..0.2) * a)).collect(),
        ];
        // Per joint: sign of the admitted half (0: both).
        let halves: [Vec<i8>; 3] = std::array::from_fn(|_| (0..n).map(|_| if case % 2 == 0 { 0 } else { r.gen_range(-1..=1) }).collect());
        let errors: [Vec<Interval>; 3] = std::array::from_fn(|b| {
            (0..n)
                .map(|j| match halves[b][j] {
                    0 => iv(0.0, radius[b]),
                    1 => Interval::new(0.0, radius[b]).unwrap(),
                    _ => Interval::new(-radius[b], 0.0).unwrap(),
                })
                .collect()
        });
        let boxes: [Vec<Interval>; 3] = std::array::from_fn(|b| (0..n).map(|j| desired[b][j] + errors[b][j]).collect());
        let balls = ErrorBalls { desired: desired.clone(), errors, radius };
        let old = v.contact_bounds(contact, &boxes[0], &boxes[1], &boxes[2], true);
        let new = v.contact_bounds_balls(contact, &boxes[0], &boxes[1], &boxes[2], &balls, true);
        for i in 0..3 {
            assert!(new[i] <= old[i], "case {case}, family {i}: ball bound {} above the box bound {}", new[i], old[i]);
            if new[i] < old[i] {
                tighter[i] += 1;
            }
        }
        for s in 0..24 {
            let truth = Model::params_from(&Float, &common::sample_true(&model, &mut r, s % 2 == 0));
            // An error vector in the ball of block b and in its half-box.
            let mut error = |b: usize| -> Vec<f64> {
                let g: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0f64)).collect();
                let norm = g.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
                let scale = if s % 3 == 0 { r.gen_range(0.0..1.0) } else { 1.0 } * radius[b] / norm;
                (0..n).map(|j| {
                    let x = g[j] * scale;
                    match halves[b][j] {
                        0 => x,
                        1 => x.abs(),
                        _ => -x.abs(),
                    }
                }).collect()
            };
            let e: [Vec<f64>; 3] = [error(0), error(1), error(2)];
            if s % 3 != 0 {
                on_sphere += 1;
            }
            let x: [Vec<f64>; 3] = std::array::from_fn(|b| {
                let d = point_in(&mut r, &desired[b]);
                (0..n).map(|j| d[j] + e[b][j]).collect()
            });
            let (f, mo) = object_wrench(&Float, &model, &truth, &RneaInput { q: &x[0], qd: &x[1], qd_aux: None, qdd: &x[2], gravity: true });
            let vals = [margin - f[2], f[0] * f[0] + f[1] * f[1] - mu * mu * f[2] * f[2], mo[0] * mo[0] + mo[1] * mo[1] - rho * rho * f[2] * f[2]];
            for i in 0..3 {
                let tol = 1e-9 * (1.0 + f[2] * f[2]);
                assert!(vals[i] <= new[i] + tol, "case {case}, family {i}: sampled {} above the ball bound {}", vals[i], new[i]);
                samples += 1;
            }
        }
    }
    eprintln!("verify error balls: {samples} samples ({on_sphere} states on the spheres); tighter than the boxes in {tighter:?} of {cases} cases");
    assert!(samples >= cases * 72 && on_sphere >= cases * 12, "too few samples: {samples}");
    assert!(tighter[1] >= cases / 2 && tighter[2] >= cases / 2, "tighter only in {tighter:?} of {cases}");
}

#[test]
fn verify_error_balls_prove_a_fast_certificate() {
    // An experiment certificate (waitr-sl, trial 0, iteration 8;
    // tests/data/verify_fast_certificate.jsonl) whose slip claim the box-only
    // bounds leave Unknown (own bound > 0) and that the ball-aware bounds
    // prove; neither refutes it, and the proved bound covers the samples.
    let model = builtin();
    let (lo, hi) = eigen(&model);
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/verify_fast_certificate.jsonl")).unwrap();
    let certs = Certificate::parse_jsonl(&text, "verify_fast_certificate.jsonl").unwrap();
    let with = Verifier::new(&model, lo, hi, VerifyOptions::default());
    let without = Verifier::new(&model, lo, hi, VerifyOptions { balls: false, ..VerifyOptions::default() });
    let (a, b) = (with.verify_all(&certs), without.verify_all(&certs));
    print_report("error balls", &a[0]);
    print_report("boxes only", &b[0]);
    assert_eq!(a[0].verdict, Verdict::Proved, "{:?}", a[0].failure());
    assert_eq!(b[0].verdict, Verdict::Unknown, "{:?}", b[0].failure());
    let (sa, sb) = (family(&a[0], "slip"), family(&b[0], "slip"));
    assert!(sb.bound.unwrap() > 0.0 && sa.bound.unwrap() <= 0.0, "slip bounds {:?} (balls) and {:?} (boxes)", sa.bound, sb.bound);
    for (name, f) in a[0].families.iter().filter(|(n, f)| f.required && n != "collision") {
        assert!(f.sampled.unwrap() <= f.bound.unwrap(), "{name}: sampled {:?} above the bound {:?}", f.sampled, f.bound);
    }
}
