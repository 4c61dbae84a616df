//! The experiment pipeline end to end through the binary: determinism for a
//! seed whatever the thread count, shards that merge into the same results as
//! one run, resumption after an interruption, `waitr plan` outputs, and bad
//! input. Trials are kept short (few iterations) so the suite stays fast; the
//! full experiment is `waitr experiment`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn waitr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_waitr"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("waitr-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{:?} failed: {}", c, String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// The trial rows without timing (which legitimately vary).
fn outcomes(dir: &Path) -> Vec<serde_json::Value> {
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    r["trials"].as_array().unwrap().iter().map(|t| serde_json::json!([t["method"], t["trial"], t["seed"], t["outcome"], t["violation"], t["iterations"]])).collect()
}

fn experiment(out: &Path, extra: &[&str]) -> Command {
    let mut c = waitr();
    c.args(["experiment", "--trials", "2", "--methods", "waitr-sl,armour-sl", "--max-iterations", "2", "--quiet", "--out"]).arg(out).args(extra);
    c
}

#[test]
fn experiment_is_deterministic_and_shards_merge_into_one_run() {
    let (a, b0, b1, m, single) = (tmp("a"), tmp("b0"), tmp("b1"), tmp("m"), tmp("single"));
    run_ok(&mut experiment(&a, &[]));
    run_ok(experiment(&single, &[]).env("RAYON_NUM_THREADS", "1"));
    run_ok(&mut experiment(&b0, &["--shard", "0/2"]));
    run_ok(&mut experiment(&b1, &["--shard", "1/2"]));
    run_ok(waitr().arg("merge").arg(&b0).arg(&b1).arg("--out").arg(&m));
    let full = outcomes(&a);
    assert_eq!(full.len(), 4, "2 trials x 2 methods");
    assert_eq!(outcomes(&single), full, "one thread gives the same outcomes");
    assert_eq!(outcomes(&m), full, "merged shards give the same outcomes");
    assert_eq!((outcomes(&b0).len(), outcomes(&b1).len()), (2, 2));
    for d in [&a, &m] {
        for f in ["results.json", "table.md", "plots/outcomes.svg", "plots/planning_time.svg"] {
            assert!(d.join(f).is_file(), "{} missing in {}", f, d.display());
        }
        let table = std::fs::read_to_string(d.join("table.md")).unwrap();
        assert!(table.contains("| WAITR + SL-HLP | 2 |") && table.contains("44 / 56 / 0"), "{table}");
        // The whole run (or both shards together) ran all four trials.
        assert!(table.contains("4 trials in all") && table.contains("ran 4 of them") && !table.contains("kept from earlier"), "{table}");
        // Every trial has its certificates and summary.
        for method in ["waitr-sl", "armour-sl"] {
            for t in 0..2 {
                let dir = d.join("trials").join(method).join(format!("{t:04}"));
                let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
                let certs = std::fs::read_to_string(dir.join("certificates.jsonl")).unwrap();
                assert_eq!(certs.lines().count() as u64, s["iterations"].as_u64().unwrap());
                assert!(s["true_parameters"]["bodies"].as_array().unwrap().len() == 8);
                // The simulation's share of the trial's time is recorded.
                let (sim, wall) = (s["simulation_wall_time"].as_f64().unwrap(), s["wall_time"].as_f64().unwrap());
                assert!(sim > 0.0 && sim < wall, "simulation {sim} s of {wall} s");
                assert_eq!(s["simulation"], serde_json::json!({"integrator": "midpoint", "dt": 0.001}));
            }
        }
        // The time split per method adds up to the trials' wall clock.
        let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("results.json")).unwrap()).unwrap();
        let rows = results["trials"].as_array().unwrap();
        assert!(rows.iter().all(|t| t["simulation_time"].as_f64().is_some_and(|x| x > 0.0 && x < t["wall_time"].as_f64().unwrap())), "{rows:?}");
        let split = table.lines().find(|l| l.starts_with("| WAITR + SL-HLP |") && l.matches('|').count() == 6).expect("a time-split row");
        let cells: Vec<f64> = split.split('|').skip(2).take(4).map(|c| c.trim().parse().unwrap()).collect();
        assert!(cells.iter().all(|&x| x >= -0.1) && (cells[1] + cells[2] + cells[3] - cells[0]).abs() < 0.2, "{split}");
    }
    // The shard with trial 0 drew the Fig. 3 plot of certified bounds vs truth.
    assert!(a.join("plots/constraints_waitr-sl.svg").is_file());
    for d in [a, b0, b1, m, single] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn experiment_resumes_from_what_an_interrupted_run_wrote() {
    let d = tmp("resume");
    run_ok(&mut experiment(&d, &[]));
    let before = outcomes(&d);
    // Simulate a kill during trial 1 of waitr-sl: its summary never got written.
    let lost = d.join("trials/waitr-sl/0001");
    std::fs::remove_file(lost.join("summary.json")).unwrap();
    std::fs::write(lost.join("summary.json.tmp"), "{\"half\": ").unwrap();
    let kept = d.join("trials/armour-sl/0000/summary.json");
    let stamp = std::fs::metadata(&kept).unwrap().modified().unwrap();
    run_ok(&mut experiment(&d, &["--resume"]));
    assert_eq!(outcomes(&d), before);
    // The table says that this invocation ran one trial and kept three, and
    // the trials' own times still cover all four.
    let table = std::fs::read_to_string(d.join("table.md")).unwrap();
    assert!(table.contains("ran 1 of them") && table.contains("the other 3 were kept"), "{table}");
    let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["jobs_run"], 1);
    let rows = results["trials"].as_array().unwrap();
    assert!(rows.len() == 4 && rows.iter().all(|t| t["wall_time"].as_f64().is_some_and(|w| w > 0.0)), "{rows:?}");
    assert_eq!(std::fs::metadata(&kept).unwrap().modified().unwrap(), stamp, "finished trials are not rerun");
    assert!(lost.join("summary.json").is_file());
    assert_eq!(results["simulation"], serde_json::json!([{"integrator": "midpoint", "dt": 0.001}]));
    // Resuming with another integrator would mix simulations: refused, with
    // the file and both settings named, and nothing rerun.
    std::fs::remove_file(lost.join("summary.json")).unwrap();
    let o = experiment(&d, &["--resume", "--integrator", "rk4"]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: --resume: ") && err.contains("summary.json: simulation: midpoint at 1 ms there, rk4 at 1 ms in this run") && err.lines().count() == 1, "{err}");
    assert!(!lost.join("summary.json").exists());
    let o = experiment(&d, &["--integrator", "euler"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--integrator: 'euler' must be rk4 or midpoint"));
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn plan_writes_certificates_trajectory_and_summary() {
    let d = tmp("plan");
    std::fs::create_dir_all(&d).unwrap();
    let world = d.join("world.json");
    run_ok(waitr().args(["world", "--seed", "7", "--out"]).arg(&world));
    let out = d.join("out");
    let o = waitr().args(["plan", "--max-iterations", "2", "--time-limit", "30", "--json", "--world"]).arg(&world).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(["goal", "safe_stop", "violation"].contains(&s["outcome"].as_str().unwrap()));
    assert_eq!(s["outcome"] == "violation", o.status.code() == Some(1));
    for key in ["world", "method", "hlp", "violation", "iterations", "planning_time", "true_parameters"] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    let tr: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap()).unwrap();
    let t = tr["t"].as_array().unwrap();
    assert!(t.len() > 1000, "at least a second at 1 kHz");
    let dt = t[1].as_f64().unwrap() - t[0].as_f64().unwrap();
    assert!(dt <= 1e-3 + 1e-12, "rate at least 1 kHz, step {dt}");
    let sample = &tr["samples"][0];
    for key in ["q", "qd", "qdd", "q_des", "qd_des", "qdd_des", "u"] {
        assert_eq!(sample[key].as_array().unwrap().len(), 7, "{key}");
    }
    let certs = std::fs::read_to_string(out.join("certificates.jsonl")).unwrap();
    assert_eq!(certs.lines().count() as u64, s["iterations"].as_u64().unwrap());
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn experiment_and_plan_reject_bad_input_with_exit_2() {
    let d = tmp("bad");
    for args in [
        vec!["experiment", "--shard", "2/2"],
        vec!["experiment", "--shard", "x"],
        vec!["experiment", "--methods", "waitr-xx"],
        vec!["experiment", "--trials", "0"],
        vec!["plan", "--world", "/nonexistent/world.json"],
        vec!["plan", "--world", "/dev/null"],
        vec!["merge", "/nonexistent/dir", "--out", "/tmp/x"],
    ] {
        let mut c = waitr();
        c.args(&args);
        if !args.contains(&"--out") {
            c.arg("--out").arg(&d);
        }
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.trim_end().lines().count() == 1, "{args:?}: {err}");
    }
    assert!(!d.join("results.json").exists(), "nothing written on bad input");
}

/// A small JSON Schema checker for the subset the repository's schemas use
/// (type, const, enum, required, properties, additionalProperties: false,
/// items, minItems, maxItems, minimum, maximum, $ref to a sibling file).
fn conforms(v: &serde_json::Value, schema: &serde_json::Value, path: &str) -> Result<(), String> {
    conforms_in(v, schema, schema, path)
}

fn conforms_in(v: &serde_json::Value, schema: &serde_json::Value, root: &serde_json::Value, path: &str) -> Result<(), String> {
    use serde_json::Value;
    if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
        if let Some(pointer) = r.strip_prefix('#') {
            let target = root.pointer(pointer).ok_or_else(|| format!("{path}: unresolved {r}"))?;
            return conforms_in(v, target, root, path);
        }
        let s: Value = serde_json::from_str(&std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas").join(r)).unwrap()).unwrap();
        return conforms_in(v, &s, &s, path);
    }
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_u64() || v.is_i64(),
            "null" => v.is_null(),
            "boolean" => v.is_boolean(),
            _ => false,
        });
        if !ok {
            return Err(format!("{path}: {v} is not of type {t}"));
        }
    }
    if let Some(c) = schema.get("const") {
        if v != c {
            return Err(format!("{path}: {v} is not {c}"));
        }
    }
    if let Some(e) = schema.get("enum").and_then(Value::as_array) {
        if !e.contains(v) {
            return Err(format!("{path}: {v} not in {e:?}"));
        }
    }
    if let (Some(x), Some(m)) = (v.as_f64(), schema.get("minimum").and_then(Value::as_f64)) {
        if x < m {
            return Err(format!("{path}: {x} < {m}"));
        }
    }
    if let (Some(x), Some(m)) = (v.as_f64(), schema.get("maximum").and_then(Value::as_f64)) {
        if x > m {
            return Err(format!("{path}: {x} > {m}"));
        }
    }
    if let Some(o) = v.as_object() {
        let props = schema.get("properties").and_then(Value::as_object);
        for r in schema.get("required").and_then(Value::as_array).into_iter().flatten() {
            if !o.contains_key(r.as_str().unwrap()) {
                return Err(format!("{path}: missing {r}"));
            }
        }
        for (k, val) in o {
            match props.and_then(|p| p.get(k)) {
                Some(s) => conforms_in(val, s, root, &format!("{path}.{k}"))?,
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => return Err(format!("{path}: unexpected key {k}")),
                None => {}
            }
        }
    }
    if let Some(a) = v.as_array() {
        if let Some(n) = schema.get("minItems").and_then(Value::as_u64) {
            if (a.len() as u64) < n {
                return Err(format!("{path}: fewer than {n} items"));
            }
        }
        if let Some(n) = schema.get("maxItems").and_then(Value::as_u64) {
            if (a.len() as u64) > n {
                return Err(format!("{path}: more than {n} items"));
            }
        }
        if let Some(items) = schema.get("items") {
            for (i, x) in a.iter().enumerate() {
                conforms_in(x, items, root, &format!("{path}[{i}]"))?;
            }
        }
    }
    Ok(())
}

fn schema(name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas").join(name)).unwrap()).unwrap()
}

#[test]
fn outputs_conform_to_their_json_schemas() {
    let d = tmp("schema");
    std::fs::create_dir_all(&d).unwrap();
    let world = d.join("world.json");
    run_ok(waitr().args(["world", "--seed", "3", "--out"]).arg(&world));
    let out = d.join("out");
    let o = waitr().args(["plan", "--max-iterations", "2", "--time-limit", "30", "--world"]).arg(&world).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.code().unwrap() <= 1, "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: &Path| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    conforms(&read(&world), &schema("world.schema.json"), "world").unwrap();
    conforms(&read(&out.join("summary.json")), &schema("summary.schema.json"), "summary").unwrap();
    conforms(&read(&out.join("trajectory.json")), &schema("trajectory.schema.json"), "trajectory").unwrap();
    let cert_schema = schema("certificate.schema.json");
    let mut n = 0;
    for line in std::fs::read_to_string(out.join("certificates.jsonl")).unwrap().lines() {
        conforms(&serde_json::from_str(line).unwrap(), &cert_schema, "certificate").unwrap();
        n += 1;
    }
    assert!(n >= 1);
    // The checker itself rejects what the schemas forbid.
    let mut bad = read(&out.join("summary.json"));
    bad["outcome"] = "crashed".into();
    assert!(conforms(&bad, &schema("summary.schema.json"), "summary").is_err());
    bad = read(&out.join("summary.json"));
    bad["extra"] = 1.into();
    assert!(conforms(&bad, &schema("summary.schema.json"), "summary").is_err());
    let _ = std::fs::remove_dir_all(d);
}
