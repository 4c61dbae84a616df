//! Any bytes as URDF: loading never panics; a model that loads is valid
//! (finite, unit axes, ordered limits) and its dynamics run.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = waitr::model::load_urdf(text, "fuzz.urdf", &Default::default()) else { return };
    for j in &model.joints {
        let norm: f64 = j.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-9, "axis not normalised");
        if let Some((lo, hi)) = j.position_limit {
            assert!(lo < hi);
        }
        assert!(j.inertial.mass >= 0.0);
    }
    let n = model.dof();
    let z = vec![0.0; n];
    let alg = waitr::spatial::Float;
    let p = model.nominal_params(&alg);
    let _ = waitr::dynamics::rnea(&alg, &model, &p, &waitr::dynamics::RneaInput { q: &z, qd: &z, qd_aux: None, qdd: &z, gravity: true });
});
