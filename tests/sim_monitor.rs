//! The simulator's monitor and the true-system sampler.

mod common;

use common::{rng, Tally};
use waitr::constraints::BoxObstacle;
use waitr::dynamics::{frame_poses, rnea, RneaInput};
use waitr::experiment::{random_world, WorldSettings};
use waitr::model::{builtin, Model};
use waitr::planner::hlp::level::{level_wrist, static_contact_ratio, static_parameter_samples};
use waitr::sim::true_params::is_psd;
use waitr::sim::{check_state, sample_true_system, true_contact_wrench, TrueSystem, ViolationKind};
use waitr::spatial::Float;

/// Gravity torques of the true system at rest (a valid input at a rest state).
fn rest_torque(model: &Model, sys: &TrueSystem, q: &[f64]) -> Vec<f64> {
    let z = vec![0.0; model.dof()];
    rnea(&Float, model, &sys.params, &RneaInput { q, qd: &z, qd_aux: None, qdd: &z, gravity: true }).tau
}

/// Level rest configurations (world starts).
fn level_configs(model: &Model, count: u64) -> Vec<Vec<f64>> {
    (0..count).map(|s| random_world(model, 100 + s, &WorldSettings { obstacles: 0, ..WorldSettings::default() }).unwrap().start).collect()
}

#[test]
fn sampled_true_parameters_lie_in_the_box_and_are_psd() {
    let model = builtin();
    let tally = Tally::new("true_parameters_in_box");
    let mut r = rng(1);
    for s in 0..400 {
        let sys = sample_true_system(&model, &mut r, s % 2 == 0);
        assert_eq!(sys.params.len(), sys.inertials.len());
        assert!(model.contact.mu_s.contains(sys.mu_s) && model.contact.patch_radius.contains(sys.patch_radius));
        for (i, b) in sys.inertials.iter().zip(model.bodies_box()) {
            let ok = b.mass.contains(i.mass) && b.com.contains(i.com) && b.inertia.contains(i.inertia) && is_psd(&i.inertia) && (0..3).all(|a| (0..3).all(|c| i.inertia[a][c] == i.inertia[c][a]));
            tally.check(ok);
        }
        if s % 2 == 0 {
            // Vertices: every mass at an end of its interval.
            assert!(sys.inertials.iter().zip(model.bodies_box()).all(|(i, b)| i.mass == b.mass.lo() || i.mass == b.mass.hi()));
        }
    }
    tally.finish(400 * 8);
    // The PSD test itself.
    assert!(is_psd(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]));
    assert!(!is_psd(&[[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]));
    assert!(!is_psd(&[[1.0, 0.0, 0.0], [0.0, -1e-9, 0.0], [0.0, 0.0, 1.0]]));
    let summary = serde_json::to_value(sample_true_system(&model, &mut r, false).summary(&model)).unwrap();
    assert_eq!(summary["bodies"].as_array().unwrap().len(), 8);
    assert!(summary["bodies"][7]["name"] == "object_link" && summary["mu_s"].is_number() && summary["patch_radius"].is_number());
    assert!(summary["bodies"][0]["inertia"][2][2].is_number() && summary["bodies"][0]["com"][0].is_number());
}

#[test]
fn violation_kinds_have_their_json_names() {
    let names = ["separation", "slip", "tip", "collision", "joint_position", "joint_velocity", "torque"];
    for (k, n) in ViolationKind::ALL.iter().zip(names) {
        assert_eq!(serde_json::to_value(k).unwrap(), n);
        assert_eq!(k.name(), n);
        assert_eq!(serde_json::from_value::<ViolationKind>(serde_json::Value::from(n)).unwrap(), *k);
    }
}

#[test]
fn monitor_reports_nothing_at_level_rest_states() {
    let model = builtin();
    let mut r = rng(2);
    let tally = Tally::new("monitor_rest_ok");
    let z = vec![0.0; 7];
    for q in level_configs(&model, 20) {
        for s in 0..10 {
            let sys = sample_true_system(&model, &mut r, s % 2 == 0);
            let u = rest_torque(&model, &sys, &q);
            tally.check(check_state(&model, &sys, &[], &q, &z, &z, &u).is_none());
        }
    }
    tally.finish(200);
}

#[test]
fn monitor_detects_slip_and_tip_on_a_tilted_tray() {
    let model = builtin();
    let z = vec![0.0; 7];
    let params = static_parameter_samples(&model, 0);
    let (mut slips, mut tips) = (0, 0);
    for q0 in level_configs(&model, 10) {
        // Tilt by turning joint 6 until ‖f_xy‖ / f_z passes μ = 0.6.
        let sys = TrueSystem::nominal(&model);
        let mut q = q0.clone();
        let mut found = None;
        for i in 1..300 {
            q[5] = q0[5] + 0.005 * i as f64;
            let (f, _) = true_contact_wrench(&model, &sys, &q, &z, &z);
            let ratio = f[0].hypot(f[1]) / f[2];
            if f[2] > 0.0 && ratio > 0.61 && ratio < 0.9 {
                found = Some(q.clone());
                break;
            }
        }
        let Some(q) = found else { continue };
        let u = rest_torque(&model, &sys, &q);
        assert_eq!(check_state(&model, &sys, &[], &q, &z, &z, &u), Some(ViolationKind::Slip));
        slips += 1;
        // With a large friction coefficient the same tilt beyond 45° tips it over.
        let sticky = TrueSystem { mu_s: 50.0, ..sys.clone() };
        let mut q2 = q0.clone();
        for i in 1..400 {
            q2[5] = q0[5] + 0.005 * i as f64;
            let (f, m) = true_contact_wrench(&model, &sticky, &q2, &z, &z);
            if f[2] > 0.0 && m[0].hypot(m[1]) > 1.05 * sticky.patch_radius * f[2] {
                let u = rest_torque(&model, &sticky, &q2);
                assert_eq!(check_state(&model, &sticky, &[], &q2, &z, &z, &u), Some(ViolationKind::Tip));
                tips += 1;
                break;
            }
        }
        assert!(static_contact_ratio(&model, &params, &q0) <= 0.5);
    }
    eprintln!("monitor: {slips} slips, {tips} tips constructed");
    assert!(slips >= 5 && tips >= 5, "slips {slips}, tips {tips}");
}

#[test]
fn monitor_detects_separation_under_downward_acceleration() {
    let model = builtin();
    let z = vec![0.0; 7];
    let mut count = 0;
    for q in level_configs(&model, 10) {
        let sys = TrueSystem::nominal(&model);
        let (f0, _) = true_contact_wrench(&model, &sys, &q, &z, &z);
        // f_z is affine in q̈ at rest: pick the joint that moves it most and
        // accelerate so that f_z becomes −f_z0.
        let slope: Vec<f64> = (0..7)
            .map(|j| {
                let mut a = z.clone();
                a[j] = 1.0;
                true_contact_wrench(&model, &sys, &q, &z, &a).0[2] - f0[2]
            })
            .collect();
        let j = (0..7).max_by(|&a, &b| slope[a].abs().total_cmp(&slope[b].abs())).unwrap();
        let mut qdd = z.clone();
        qdd[j] = -2.0 * f0[2] / slope[j];
        let (f, _) = true_contact_wrench(&model, &sys, &q, &z, &qdd);
        assert!(f[2] < 0.0);
        let u = rest_torque(&model, &sys, &q);
        assert_eq!(check_state(&model, &sys, &[], &q, &z, &qdd, &u), Some(ViolationKind::Separation));
        count += 1;
    }
    assert_eq!(count, 10);
}

#[test]
fn monitor_detects_collisions_and_limit_violations() {
    let model = builtin();
    let z = vec![0.0; 7];
    let sys = TrueSystem::nominal(&model);
    let mut checked = 0;
    for q in level_configs(&model, 10) {
        let u = rest_torque(&model, &sys, &q);
        let frames = frame_poses(&model, &q);
        // An obstacle on the tray (at the object), and one at the tray box of
        // the merged fixed link (its box now lives in the bracelet frame).
        let obj = frames.iter().find(|f| f.link == "object_link").unwrap();
        let on_tray = BoxObstacle::axis_aligned([obj.p[0], obj.p[1], obj.p[2] + 0.03], [0.01; 3]);
        assert_eq!(check_state(&model, &sys, &[on_tray], &q, &z, &z, &u), Some(ViolationKind::Collision));
        let br = frames.iter().find(|f| f.link == "bracelet_link").unwrap();
        let tray_box = model.collision_boxes.iter().filter(|b| b.link == "bracelet_link").max_by(|a, b| a.center[2].abs().total_cmp(&b.center[2].abs())).unwrap();
        let c: [f64; 3] = std::array::from_fn(|i| br.p[i] + (0..3).map(|k| br.r[i][k] * tray_box.center[k]).sum::<f64>());
        assert_eq!(check_state(&model, &sys, &[BoxObstacle::axis_aligned(c, [0.005; 3])], &q, &z, &z, &u), Some(ViolationKind::Collision));
        // Far away: nothing.
        assert_eq!(check_state(&model, &sys, &[BoxObstacle::axis_aligned([5.0, 5.0, 5.0], [0.1; 3])], &q, &z, &z, &u), None);
        // Velocity of joint 7 above its limit.
        let mut qd = z.clone();
        qd[6] = model.joints[6].velocity_limit + 0.01;
        assert_eq!(check_state(&model, &sys, &[], &q, &qd, &z, &u), Some(ViolationKind::JointVelocity));
        qd[6] = model.joints[6].velocity_limit - 0.01;
        assert_eq!(check_state(&model, &sys, &[], &q, &qd, &z, &u), None);
        // Torque above the limit (joint 1 carries no gravity load).
        let mut u2 = u.clone();
        u2[0] = model.joints[0].torque_limit + 0.1;
        assert_eq!(check_state(&model, &sys, &[], &q, &z, &z, &u2), Some(ViolationKind::Torque));
        u2[0] = -model.joints[0].torque_limit - 0.1;
        assert_eq!(check_state(&model, &sys, &[], &q, &z, &z, &u2), Some(ViolationKind::Torque));
        checked += 1;
    }
    // Joint position beyond a limit with the tray level: joint 4 past its
    // upper limit, the wrist re-solved without limits.
    let wide = vec![(-10.0, 10.0); 7];
    let mut beyond = 0;
    for q0 in level_configs(&model, 10) {
        let mut q = q0.clone();
        q[3] = model.joints[3].position_limit.unwrap().1 + 0.02;
        let (lo6, hi6) = model.joints[5].position_limit.unwrap();
        if !level_wrist(&model, &mut q, &wide) || !(lo6..=hi6).contains(&q[5]) {
            continue;
        }
        let u = rest_torque(&model, &sys, &q);
        assert_eq!(check_state(&model, &sys, &[], &q, &z, &z, &u), Some(ViolationKind::JointPosition));
        q[3] -= 0.04;
        let u = rest_torque(&model, &sys, &q);
        assert_ne!(check_state(&model, &sys, &[], &q, &z, &z, &u), Some(ViolationKind::JointPosition));
        beyond += 1;
    }
    eprintln!("monitor: {checked} collision/limit states, {beyond} joint-position states");
    assert!(checked == 10 && beyond >= 3, "{beyond}");
}

#[test]
fn monitor_checks_contact_before_everything_else() {
    let model = builtin();
    let z = vec![0.0; 7];
    let sys = TrueSystem::nominal(&model);
    let q = level_configs(&model, 1).remove(0);
    // Separation, with an obstacle on the tray, joint velocity and torque also violated.
    let mut qdd = z.clone();
    qdd[1] = 1e4;
    let (f, _) = true_contact_wrench(&model, &sys, &q, &z, &qdd);
    let qdd = if f[2] < 0.0 { qdd } else { qdd.iter().map(|x| -x).collect() };
    let obj = frame_poses(&model, &q).into_iter().find(|f| f.link == "object_link").unwrap();
    let mut qd = z.clone();
    qd[0] = 10.0;
    let u = vec![1e3; 7];
    let got = check_state(&model, &sys, &[BoxObstacle::axis_aligned(obj.p, [0.01; 3])], &q, &qd, &qdd, &u);
    assert!(matches!(got, Some(ViolationKind::Separation | ViolationKind::Slip | ViolationKind::Tip)), "{got:?}");
    // Without the contact problem, collision comes before the limits.
    let u0 = rest_torque(&model, &sys, &q);
    let mut u = u0.clone();
    u[0] = 1e3;
    let got = check_state(&model, &sys, &[BoxObstacle::axis_aligned(obj.p, [0.01; 3])], &q, &z, &z, &u);
    assert_eq!(got, Some(ViolationKind::Collision));
}
