//! Bad input on every file-reading command path: exit code 2, one line
//! `error: …` naming the file (and the field where there is one), and no
//! output file left behind.

use std::path::PathBuf;
use std::process::Command;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("waitr-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn file(name: &str, text: &str) -> String {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// Runs the binary and checks the bad-input contract.
fn bad(args: &[&str], must_mention: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_waitr")).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: exit {:?}, stderr {err}", o.status.code());
    assert!(err.starts_with("error: ") && err.trim_end().lines().count() == 1, "{args:?}: not one error line: {err}");
    for m in must_mention {
        assert!(err.contains(m), "{args:?}: '{m}' not in: {err}");
    }
    assert!(o.stdout.is_empty(), "{args:?}: printed output on bad input");
}

fn world_text(start: &str, obstacles: &str) -> String {
    format!(r#"{{"format":"waitr-world/1","seed":1,"start":{start},"goal":[0.3,-0.5,0,-1.5,0,0.5,0],"obstacles":{obstacles}}}"#)
}

const LEVEL: &str = "[0,-0.5,0,-1.5,0,0.43,0]";

#[test]
fn bad_world_files_are_rejected_with_the_file_and_field() {
    let out = dir().join("plan-out");
    let plan = |w: &str| vec!["plan".to_string(), "--world".into(), w.to_string(), "--out".into(), out.to_string_lossy().into_owned()];
    let check = |w: String, must: &[&str]| {
        let a = plan(&w);
        let refs: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        let mut m = vec![w.as_str()];
        m.extend_from_slice(must);
        bad(&refs, &m);
    };
    check("/nonexistent/world.json".into(), &["cannot read"]);
    check(file("empty.json", ""), &[]);
    check(file("invalid.json", "{\"format\": "), &[]);
    check(file("types.json", &world_text("\"zero\"", "[]")), &["start"]);
    check(file("length.json", &world_text("[0,0,0]", "[]")), &["start"]);
    check(file("limits.json", &world_text("[0,3.0,0,-1.5,0,0.5,0]", "[]")), &["start"]);
    check(file("inside.json", &world_text(LEVEL, r#"[{"center":[0,0,0.2],"half_extents":[0.1,0.1,0.1]}]"#)), &["obstacles[0]"]);
    check(file("negative.json", &world_text(LEVEL, r#"[{"center":[1,1,1],"half_extents":[-0.1,0.1,0.1]}]"#)), &["obstacles[0]"]);
    check(file("huge.json", &world_text("[0,-0.5,0,-1.5,0,0.5,1e999]", "[]")), &[]);
    assert!(!out.join("summary.json").exists() && !out.join("certificates.jsonl").exists(), "no output on bad input");
}

#[test]
fn bad_certificate_files_are_rejected() {
    bad(&["verify", "/nonexistent/certificates.jsonl"], &["/nonexistent/certificates.jsonl"]);
    let empty = file("empty.jsonl", "");
    bad(&["verify", &empty], &["empty.jsonl", "empty"]);
    let invalid = file("invalid.jsonl", "{\"format\":\n");
    bad(&["verify", &invalid], &["invalid.jsonl"]);
    let wrong = file("wrong.jsonl", "{\"format\": \"something-else\"}\n");
    bad(&["verify", &wrong], &["wrong.jsonl"]);
    let corpus = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/corpus/certificate_verify/one.jsonl")).unwrap();
    let cut = file("cut.jsonl", &corpus[..corpus.len() / 2]);
    bad(&["verify", &cut], &["cut.jsonl", "truncated"]);
    let edited = file("edited.jsonl", &corpus.replacen("\"t_p\":1.0", "\"t_p\":0.5", 1));
    bad(&["verify", &edited], &["edited.jsonl", "digest"]);
}

#[test]
fn bad_model_and_option_input_is_rejected() {
    let z = "0,0,0,0,0,0,0";
    let lohi = file("lohi.json", r#"{"contact": {"mu_s": [0.7, 0.5], "patch_radius": [0.02, 0.03]}}"#);
    bad(&["model", "show", "--uncertainty-file", &lohi], &["lohi.json", "mu_s"]);
    let empty = file("empty-extras.json", "");
    bad(&["model", "show", "--uncertainty-file", &empty], &["empty-extras.json"]);
    let types = file("types-extras.json", r#"{"armature": "big"}"#);
    bad(&["model", "show", "--uncertainty-file", &types], &["types-extras.json", "armature"]);
    let urdf = file("empty.urdf", "");
    bad(&["dynamics", "--model", &urdf, "--q", z, "--qd", z, "--qdd", z], &["empty.urdf"]);
    bad(&["dynamics", "--q", "0,0,0,0,0,0,inf", "--qd", z, "--qdd", z], &["--q", "value 7"]);
    bad(&["reach", "--q0", z, "--qd0", z, "--qdd0", z, "--k", "0,0,0,0,0,0,2"], &["--k", "outside"]);
    bad(&["world", "--seed", "1", "--side-min", "0.1", "--side-max", "0.01", "--out", &dir().join("w.json").to_string_lossy()], &[]);
    bad(&["world", "--seed", "1", "--hold-factor", "0", "--out", &dir().join("w.json").to_string_lossy()], &["--hold-factor", "positive"]);
    bad(&["experiment", "--trials", "1", "--hold-factor=nan", "--out", &dir().join("exp").to_string_lossy()], &["--hold-factor", "positive"]);
    bad(&["soundness", "--claims", "nope"], &["--claims", "nope"]);
    bad(&["plan", "--world", "/dev/null", "--time-limit=-1"], &["--time-limit"]);
    assert!(!dir().join("w.json").exists());
    assert!(!dir().join("exp").exists());
}
