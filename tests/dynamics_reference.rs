//! Float dynamics against Pinocchio 4.1 reference vectors
//! (`tests/data/pinocchio_reference.json`, made by
//! `tests/reference/make_pinocchio_vectors.py`): torques, gravity, bias
//! forces, mass matrix and the contact wrench, for Kinova's arm, the WAITR
//! reference simulation model and the built-in model, with and without
//! armature. Agreement: `|ours − theirs| ≤ 1e-9 |theirs| + 1e-12`.

use serde_json::Value;
use waitr::dynamics::{bias_forces, gravity_torques, mass_matrix, rnea, RneaInput};
use waitr::model::{load_urdf, LoadOptions, Model};
use waitr::spatial::Float;

fn load_case(case: &Value) -> Model {
    let root = env!("CARGO_MANIFEST_DIR");
    let file = case["model_file"].as_str().unwrap();
    let text = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
    let armature = case["armature"].as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap()).collect());
    let object_link = case["object_link"].as_str().map(String::from);
    load_urdf(&text, file, &LoadOptions { object_link, armature, ..LoadOptions::default() }).unwrap()
}

fn vec(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn close(ours: f64, theirs: f64) -> bool {
    (ours - theirs).abs() <= 1e-9 * theirs.abs() + 1e-12
}

#[test]
fn dynamics_matches_pinocchio_reference() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio_reference.json")).unwrap();
    let data: Value = serde_json::from_str(&text).unwrap();
    let mut compared = 0usize;
    let mut cases = 0;
    let mut worst = 0.0f64;
    for case in data["cases"].as_array().unwrap() {
        let model = load_case(case);
        let params = model.nominal_params(&Float);
        let id = case["id"].as_str().unwrap();
        cases += 1;
        for (s, st) in case["states"].as_array().unwrap().iter().enumerate() {
            let (q, qd, qdd) = (vec(&st["q"]), vec(&st["qd"]), vec(&st["qdd"]));
            let out = rnea(&Float, &model, &params, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true });
            let mut check = |what: &str, ours: &[f64], theirs: &[f64]| {
                assert_eq!(ours.len(), theirs.len(), "{id} state {s} {what}: length");
                for (k, (&a, &b)) in ours.iter().zip(theirs).enumerate() {
                    worst = worst.max((a - b).abs() / (b.abs() + 1e-3));
                    assert!(close(a, b), "{id} state {s} ({}) {what}[{k}]: ours {a:e}, Pinocchio {b:e}", st["kind"]);
                    compared += 1;
                }
            };
            check("tau", &out.tau, &vec(&st["tau"]));
            check("gravity", &gravity_torques(&model, &params, &q), &vec(&st["gravity"]));
            check("nle", &bias_forces(&model, &params, &q, &qd), &vec(&st["nle"]));
            let m = mass_matrix(&model, &q);
            let flat: Vec<f64> = m.concat();
            let theirs: Vec<f64> = st["M"].as_array().unwrap().iter().flat_map(vec).collect();
            check("M", &flat, &theirs);
            if let Some(f) = st.get("contact_force") {
                let (force, moment) = out.contact.expect("model has an object");
                check("contact_force", &force, &vec(f));
                check("contact_moment", &moment, &vec(&st["contact_moment"]));
            } else {
                assert!(out.contact.is_none() || case["object_link"].is_string());
            }
        }
    }
    eprintln!("pinocchio reference: {cases} cases, {compared} numbers compared, worst relative difference {worst:e}");
    assert!(cases >= 6 && compared > 10_000, "compared only {compared} numbers in {cases} cases");
}
