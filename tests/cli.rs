//! End-to-end tests of the `waitr` binary: outputs, JSON keys, and bad input
//! (exit code 2, exactly one line `error: …` naming the file, field, reason).

use std::path::PathBuf;
use std::process::Command;

fn waitr(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_waitr")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn tmp(name: &str, text: &str) -> String {
    let dir: PathBuf = std::env::temp_dir().join(format!("waitr-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// A copy of a file of `tests/data/models/` in the temporary directory
/// (commands write a URDF's eigenvalue cache beside it, not in tests/data).
fn model_copy(name: &str, as_name: &str) -> String {
    tmp(as_name, &std::fs::read_to_string(format!("{}/tests/data/models/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap())
}

const Z7: &str = "0,0,0,0,0,0,0";

/// Stdout of `waitr ARGS MODEL_OPTIONS`, which must exit 0.
fn succeeds_with(args: &[&str], model_options: &[&str]) -> String {
    let all: Vec<&str> = args.iter().chain(model_options).copied().collect();
    let (code, stdout, stderr) = waitr(&all);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    stdout
}

/// A two-joint arm; `$EXTRA` is replaced to make it bad in one way.
fn arm(extra_joint: &str, link2_inertial: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="base"/>
  <joint name="j1" type="revolute"><origin xyz="0 0 0.1" rpy="0 0 0"/><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="continuous"><origin xyz="0.3 0 0" rpy="0 0 0"/><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/><limit effort="5" velocity="1"/></joint>
  <link name="l2">{link2_inertial}</link>
  {extra_joint}
</robot>"#
    )
}

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn expect_bad_input(args: &[&str], must_mention: &[&str]) {
    let (code, stdout, stderr) = waitr(args);
    assert_eq!(code, 2, "{args:?}: exit code {code}, stderr {stderr}");
    assert!(stdout.is_empty(), "{args:?}: half-written output on stdout: {stdout}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {stderr}");
    for m in must_mention {
        assert!(lines[0].contains(m), "{args:?}: '{}' does not mention '{m}'", lines[0]);
    }
}

#[test]
fn cli_dynamics_json_has_the_stable_keys() {
    let (code, out, _) = waitr(&["dynamics", "--q", "0.1,-0.2,0.3,-1,0.5,1,0", "--qd", Z7, "--qdd", Z7, "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["tau"].as_array().unwrap().len(), 7);
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 7);
    let f = v["contact_wrench"]["force"].as_array().unwrap();
    assert_eq!(f.len(), 3);
    assert_eq!(v["contact_wrench"]["moment"].as_array().unwrap().len(), 3);
    // At rest the tray carries the object's weight: |f| = m g.
    let norm: f64 = f.iter().map(|x| x.as_f64().unwrap().powi(2)).sum::<f64>().sqrt();
    assert!((norm - 0.1715 * 9.81).abs() < 1e-9, "|f| = {norm}");
}

#[test]
fn cli_dynamics_without_object_has_no_contact_wrench() {
    let urdf = tmp("noobj.urdf", &arm("", GOOD_INERTIAL));
    let (code, out, err) = waitr(&["dynamics", "--model", &urdf, "--q", "0.1,0.2", "--qd", "0,0", "--qdd", "0,0", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v.get("contact_wrench").is_none());
    assert_eq!(v["tau"].as_array().unwrap().len(), 2);
}

#[test]
fn cli_model_show_lists_bodies_and_object() {
    let (code, out, _) = waitr(&["model", "show", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dof"], 7);
    assert_eq!(v["object"]["link"], "object_link");
    assert_eq!(v["joints"][0]["position_limit"], serde_json::Value::Null, "joint 1 is continuous");
    assert_eq!(v["joints"][1]["position_limit"][1], 2.41);
    assert_eq!(v["joints"][6]["torque_limit"], 29.4);
    let mi = v["object"]["mass_interval"].as_array().unwrap();
    assert!(mi[0].as_f64().unwrap() < 0.1715 * 0.97 + 1e-12 && mi[1].as_f64().unwrap() > 0.1715 * 1.03 - 1e-12);
    let (code, text, _) = waitr(&["model", "show"]);
    assert_eq!(code, 0);
    assert!(text.contains("object_link") && text.contains("joint_7"));
}

#[test]
fn cli_armature_and_uncertainty_file_are_applied() {
    let (_, out, _) = waitr(&["model", "show", "--json", "--armature", "1,2,3,4,5,6,7"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["joints"][3]["armature"], 4.0);
    let unc = tmp("unc.json", r#"{"uncertainty": {"default": {"mass": 0.1, "inertia": 0.1}}, "contact": {"mu_s": [0.5, 0.7], "patch_radius": [0.02, 0.03]}}"#);
    let (code, out, err) = waitr(&["model", "show", "--json", "--uncertainty-file", &unc]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["contact"]["mu_s"][0], 0.5);
    let mi = v["object"]["mass_interval"].as_array().unwrap();
    assert!(mi[0].as_f64().unwrap() <= 0.1715 * 0.9 && mi[1].as_f64().unwrap() >= 0.1715 * 1.1);
}

#[test]
fn cli_bad_input_exits_2_with_one_line() {
    let dyn_args = |model: &str| -> Vec<String> { ["dynamics", "--model", model, "--q", "0,0", "--qd", "0,0", "--qdd", "0,0"].map(String::from).to_vec() };
    let run = |model: String, must: &[&str]| {
        let a = dyn_args(&model);
        let refs: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        expect_bad_input(&refs, must);
    };
    run(tmp("malformed.urdf", "<robot name='x'><link name='a'>"), &["malformed.urdf", "malformed URDF"]);
    run(tmp("negmass.urdf", &arm("", r#"<inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#)), &["negmass.urdf", "l2", "negative mass"]);
    run(tmp("notpsd.urdf", &arm("", r#"<inertial><mass value="1"/><inertia ixx="1" ixy="5" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#)), &["notpsd.urdf", "l2", "positive semidefinite"]);
    run(tmp("nanmass.urdf", &arm("", r#"<inertial><mass value="nan"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#)), &["nanmass.urdf", "l2", "finite"]);
    run(tmp("noinertiatag.urdf", &arm("", r#"<inertial><mass value="1"/></inertial>"#)), &["noinertiatag.urdf"]);
    run(
        tmp("prismatic.urdf", &arm(r#"<joint name="slide" type="prismatic"><parent link="l2"/><child link="l3"/><axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint><link name="l3"/>"#, GOOD_INERTIAL)),
        &["prismatic.urdf", "slide", "unsupported joint type"],
    );
    run(
        tmp("branch.urdf", &arm(r#"<joint name="j3" type="revolute"><parent link="l1"/><child link="l3"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint><link name="l3"/>"#, GOOD_INERTIAL)),
        &["branch.urdf", "branching"],
    );
    run("/nonexistent/robot.urdf".into(), &["/nonexistent/robot.urdf", "cannot read"]);
    expect_bad_input(&["dynamics", "--q", "0,0", "--qd", Z7, "--qdd", Z7], &["--q", "7 joints"]);
    expect_bad_input(&["dynamics", "--q", "0,0,nan,0,0,0,0", "--qd", Z7, "--qdd", Z7], &["--q", "value 3", "finite"]);
    expect_bad_input(&["dynamics", "--q", "0,0,x,0,0,0,0", "--qd", Z7, "--qdd", Z7], &["--q", "value 3", "not a number"]);
    expect_bad_input(&["dynamics", "--armature", "1,2", "--q", Z7, "--qd", Z7, "--qdd", Z7], &["--armature", "7 joints"]);
    expect_bad_input(&["dynamics", "--object-link", "nope", "--q", Z7, "--qd", Z7, "--qdd", Z7], &["nope", "does not exist"]);
    let bad_json = tmp("bad.json", r#"{"uncertainty": {"default": {"mass": -0.1}}}"#);
    expect_bad_input(&["model", "show", "--uncertainty-file", &bad_json], &["bad.json", "uncertainty.default.mass"]);
    let unknown = tmp("unknown.json", r#"{"uncertanity": {}}"#);
    expect_bad_input(&["model", "show", "--uncertainty-file", &unknown], &["unknown.json", "uncertanity"]);
    expect_bad_input(&["no-such-command"], &["no-such-command"]);
}

#[test]
fn cli_reach_json_has_the_stable_keys_and_tracking_widens() {
    let q0 = "0,-0.5,0,-1.5,0,0.5,0";
    let args = |extra: &[&str]| -> serde_json::Value {
        let mut a = vec!["reach", "--q0", q0, "--qd0", Z7, "--qdd0", Z7, "--k", "0.3,0,-0.2,0,0,0.5,0", "--n-t", "8", "--json"];
        a.extend_from_slice(extra);
        let (code, out, err) = waitr(&a);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str(&out).unwrap()
    };
    let v = args(&[]);
    for key in ["eps_p", "eps_v", "t_f", "eta", "accel_bound", "intervals"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let iv = &v["intervals"][3];
    assert_eq!(iv["t"].as_array().unwrap().len(), 2);
    assert_eq!(iv["force"].as_array().unwrap().len(), 3);
    assert_eq!(iv["moment"][2].as_array().unwrap().len(), 2);
    for key in ["h_sep", "h_slip", "h_tip"] {
        assert!(iv[key].is_number());
    }
    let exact = args(&["--uncertainty", "0", "--tracking", "off"]);
    assert_eq!(exact["eps_p"], 0.0);
    let width = |v: &serde_json::Value| v["intervals"][3]["force"][2][1].as_f64().unwrap() - v["intervals"][3]["force"][2][0].as_f64().unwrap();
    assert!(width(&exact) < width(&v), "tracking and uncertainty must widen the enclosure");
    assert!(width(&exact) < 0.02, "exact-model enclosure too wide: {}", width(&exact));
}

#[test]
fn cli_reach_bad_input_exits_2() {
    let q0 = "0,-0.5,0,-1.5,0,0.5,0";
    expect_bad_input(&["reach", "--q0", q0, "--qd0", Z7, "--qdd0", Z7, "--k", "0,0,0,1.5,0,0,0"], &["--k", "outside [-1, 1]"]);
    expect_bad_input(&["reach", "--q0", q0, "--qd0", Z7, "--qdd0", Z7, "--k", Z7, "--tracking", "maybe"], &["--tracking"]);
    expect_bad_input(&["reach", "--q0", q0, "--qd0", Z7, "--qdd0", Z7, "--k", Z7, "--uncertainty", "1.5"], &["--uncertainty"]);
    let urdf = tmp("noobj2.urdf", &arm("", GOOD_INERTIAL));
    expect_bad_input(&["reach", "--model", &urdf, "--q0", "0,0", "--qd0", "0,0", "--qdd0", "0,0", "--k", "0,0"], &["no object"]);
}

#[test]
fn cli_a_urdf_without_armature_is_bad_input_that_names_the_remedy() {
    // The WAITR simulation model's URDF has no armature: its smallest mass
    // matrix eigenvalue (about 3.5e-4, the wrist) cannot be bounded away
    // from zero, and the controller's tracking bound needs such a bound.
    let urdf = model_copy("waitr_sim.urdf", "no_armature.urdf");
    let q = "0,0.3,0,1.2,0,0.9,0";
    for args in [vec!["certify-model", "--model", &urdf], vec!["reach", "--model", &urdf, "--q0", q, "--qd0", Z7, "--qdd0", Z7, "--k", Z7]] {
        expect_bad_input(&args, &["no_armature.urdf", "eigenvalues", "--armature"]);
    }
    // Worlds need the bounds for their hold test, unless it is switched off.
    let world = tmp("no_armature_world.json", "");
    std::fs::remove_file(&world).unwrap();
    expect_bad_input(&["world", "--model", &urdf, "--seed", "1", "--out", &world], &["no_armature.urdf", "--armature", "--hold-factor inf"]);
    assert!(!std::path::Path::new(&world).exists());
    let (code, _, err) = waitr(&["world", "--model", &urdf, "--seed", "1", "--hold-factor", "inf", "--out", &world]);
    assert_eq!(code, 0, "{err}");
    // With the armature given, the bound is the smallest of it.
    let (code, out, err) = waitr(&["certify-model", "--model", &urdf, "--armature", "8,12,9,11.5,8.5,8.8,8.8", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["sigma_m"].as_f64(), Some(8.0));
}

#[test]
fn cli_plans_simulates_and_verifies_on_a_urdf_that_is_not_the_builtin_model() {
    // The WAITR simulation model's URDF (its own tree, object `cube_link`)
    // with an uncertainty file for what URDF cannot say: the whole chain
    // world → plan (simulated on its true system) → verify, on files only.
    let (urdf, extras) = (model_copy("waitr_sim.urdf", "waitr_sim.urdf"), model_copy("waitr_sim.extras.json", "waitr_sim.extras.json"));
    let dir = std::path::Path::new(&urdf).parent().unwrap().to_path_buf();
    let (world, out) = (dir.join("world.json").to_string_lossy().into_owned(), dir.join("trial").to_string_lossy().into_owned());
    let model = ["--model", urdf.as_str(), "--uncertainty-file", extras.as_str()];
    let run = |args: &[&str]| succeeds_with(args, &model);
    run(&["world", "--seed", "1", "--out", &world]);
    run(&["plan", "--world", &world, "--method", "waitr", "--hlp", "sl", "--max-iterations", "3", "--out", &out]);
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("trial/summary.json")).unwrap()).unwrap();
    assert!(summary["violation"].is_null(), "{}", summary["violation"]);
    let certs = std::fs::read_to_string(dir.join("trial/certificates.jsonl")).unwrap();
    let plans = certs.lines().filter(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["decision"] == "plan").count();
    assert!(plans >= 1, "no certified plan on the URDF model");
    let v: serde_json::Value = serde_json::from_str(&run(&["verify", &out, "--json"])).unwrap();
    assert_eq!((v["proved"].as_u64(), v["refuted"].as_u64(), v["unknown"].as_u64()), (Some(certs.lines().count() as u64), Some(0), Some(0)));
    // Against the built-in model (the model options forgotten) every
    // certificate is refuted, and the answer names the model it was made with.
    let (code, stdout, _) = waitr(&["verify", &out]);
    assert_eq!(code, 1);
    assert!(stdout.contains("Refuted") && stdout.contains(&urdf) && stdout.contains("pass the model options"), "{stdout}");
}

#[test]
fn cli_worlds_on_a_urdf_with_its_own_torque_limits_start_where_the_controller_can_hold() {
    // waitr_sim.urdf with the built-in armature but the URDF's own effort
    // limits (39 N·m, 9 N·m at the wrist): holding a level pose often takes
    // more than 0.9 of a limit (armature · K_r ε_v alone is about 4.4 N·m
    // at the wrist). Without the hold test, world seed 1 starts at a pose
    // that needs 1.02 of the wrist's limit, and no plan from it could be
    // certified; with it, the first plan is.
    let urdf = model_copy("waitr_sim.urdf", "own_limits.urdf");
    let mut extras: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(model_copy("waitr_sim.extras.json", "own_limits.extras.json")).unwrap()).unwrap();
    extras.as_object_mut().unwrap().remove("torque_limits");
    let extras = tmp("own_limits.extras.json", &extras.to_string());
    let model = ["--model", urdf.as_str(), "--uncertainty-file", extras.as_str()];
    let run = |args: &[&str]| succeeds_with(args, &model);
    let (held, free, out) = (tmp("own_limits_world.json", ""), tmp("own_limits_free.json", ""), tmp("own_limits_trial", ""));
    std::fs::remove_file(&out).unwrap();
    run(&["world", "--seed", "1", "--out", &held]);
    run(&["world", "--seed", "1", "--hold-factor", "inf", "--out", &free]);
    let start = |path: &str| serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(path).unwrap()).unwrap()["start"].clone();
    assert_ne!(start(&held), start(&free), "the hold test changed nothing for this seed");
    run(&["plan", "--world", &held, "--method", "waitr", "--hlp", "sl", "--max-iterations", "1", "--out", &out]);
    let first: serde_json::Value = serde_json::from_str(std::fs::read_to_string(std::path::Path::new(&out).join("certificates.jsonl")).unwrap().lines().next().unwrap()).unwrap();
    assert_eq!(first["decision"], "plan", "the first plan from a held start was not certified");
}

#[test]
fn a_reader_closing_the_pipe_early_is_no_panic() {
    // The read end is closed before the binary writes its JSON: the write
    // fails with EPIPE. That must end the process quietly (as SIGPIPE
    // does other tools), not as a panic of `println!`. Repeated, since the
    // binary might write before the pipe is closed.
    use std::process::Stdio;
    let mut broken = 0;
    for _ in 0..5 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_waitr")).args(["model", "show", "--json"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "panic on a closed pipe: {err}");
        broken += (out.status.code().is_none()) as usize;
    }
    // At least one run met the closed pipe (killed by SIGPIPE, no exit code).
    assert!(broken > 0, "no run wrote to a closed pipe");
}

/// `waitr bench` for both methods: the files it writes hold the timing
/// statistics (ordered median ≤ p95 ≤ max, positive), the method, and the
/// count of iterations it timed; ARMOUR's go beside WAITR's, not over them.
#[test]
fn cli_bench_times_both_methods_into_their_own_files() {
    let dir = std::env::temp_dir().join(format!("waitr-cli-bench-{}", std::process::id()));
    let out = dir.to_string_lossy().into_owned();
    for (method, stem) in [("waitr", "planner"), ("armour", "planner-armour")] {
        let (code, stdout, stderr) = waitr(&["bench", "--method", method, "--worlds", "1", "--iterations", "2", "--out", &out, "--json"]);
        assert_eq!(code, 0, "{stderr}");
        let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let on_disk: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{stem}.json"))).unwrap()).unwrap();
        assert_eq!(doc, on_disk);
        assert_eq!(doc["method"], method);
        let n = doc["iterations"].as_u64().unwrap();
        assert!((1..=2).contains(&n), "{n} iterations");
        for part in ["planning_time", "reach_time", "optimise_time"] {
            let t = &doc[part];
            let (median, p95, max) = (t["median"].as_f64().unwrap(), t["p95"].as_f64().unwrap(), t["max"].as_f64().unwrap());
            assert!(median > 0.0 && median <= p95 && p95 <= max, "{part}: {t}");
        }
        let md = std::fs::read_to_string(dir.join(format!("{stem}.md"))).unwrap();
        assert!(md.contains(if method == "waitr" { "WAITR + straight-line HLP" } else { "ARMOUR + straight-line HLP" }), "{md}");
    }
    // WAITR's report is still there, untouched by the ARMOUR run.
    assert!(std::fs::read_to_string(dir.join("planner.json")).unwrap().contains("\"method\": \"waitr\""));
    expect_bad_input(&["bench", "--method", "rrt", "--out", &out], &["--method", "rrt"]);
    let _ = std::fs::remove_dir_all(dir);
}
