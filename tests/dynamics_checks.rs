//! Internal cross-checks of the dynamics algorithms against each other, and
//! soundness of the interval RNEA over sampled parameters and states.

mod common;

use common::{rng, Tally};
use rand::Rng;
use waitr::dynamics::{crba, forward_dynamics, mass_matrix, rnea, RneaInput};
use waitr::interval::Interval;
use waitr::model::{builtin, BodyParams, Inertial, Model};
use waitr::spatial::{mat_t_vec, Float, Intervals};

fn random_state(r: &mut impl Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| r.gen_range(-scale..scale)).collect()
}

fn tau(model: &Model, params: &[BodyParams<Float>], q: &[f64], qd: &[f64], qdd: &[f64], gravity: bool) -> Vec<f64> {
    rnea(&Float, model, params, &RneaInput { q, qd, qd_aux: None, qdd, gravity }).tau
}

#[test]
fn crba_columns_equal_rnea_with_unit_accelerations() {
    let model = builtin();
    let params = model.nominal_params(&Float);
    let n = model.dof();
    let mut r = rng(1);
    let mut checked = 0;
    for _ in 0..50 {
        let q = random_state(&mut r, n, 3.0);
        let qd = random_state(&mut r, n, 1.5);
        let m = mass_matrix(&model, &q);
        let bias = tau(&model, &params, &q, &qd, &vec![0.0; n], true);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let col = tau(&model, &params, &q, &qd, &e, true);
            for i in 0..n {
                let want = col[i] - bias[i];
                assert!((m[i][j] - want).abs() < 1e-10 * (1.0 + want.abs()), "M[{i}][{j}] = {} vs RNEA {want}", m[i][j]);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 50 * n * n);
}

#[test]
fn forward_dynamics_inverts_rnea() {
    let model = builtin();
    let params = model.nominal_params(&Float);
    let n = model.dof();
    let mut r = rng(2);
    for _ in 0..100 {
        let q = random_state(&mut r, n, 3.0);
        let qd = random_state(&mut r, n, 1.5);
        let qdd = random_state(&mut r, n, 5.0);
        let t = tau(&model, &params, &q, &qd, &qdd, true);
        let back = forward_dynamics(&model, &params, &q, &qd, &t).unwrap();
        for k in 0..n {
            assert!((back[k] - qdd[k]).abs() < 1e-9 * (1.0 + qdd[k].abs()), "q̈[{k}]: {} vs {}", back[k], qdd[k]);
        }
    }
}

/// Rotation of the contact frame in the base frame at `q` (float forward kinematics).
fn contact_rotation(model: &Model, q: &[f64]) -> [[f64; 3]; 3] {
    waitr::dynamics::frame_poses(model, q).last().unwrap().r
}

#[test]
fn static_arm_contact_force_is_object_weight() {
    // At rest, the tray carries the object's weight: f = Rᵀ (0, 0, m g), and
    // the moment about the contact origin is c × f.
    let model = builtin();
    let params = model.nominal_params(&Float);
    let n = model.dof();
    let obj = model.object.as_ref().unwrap();
    let mut r = rng(3);
    for _ in 0..100 {
        let q = random_state(&mut r, n, 3.0);
        let zero = vec![0.0; n];
        let out = rnea(&Float, &model, &params, &RneaInput { q: &q, qd: &zero, qd_aux: None, qdd: &zero, gravity: true });
        let (f, m) = out.contact.unwrap();
        let want = mat_t_vec(&contact_rotation(&model, &q), &[0.0, 0.0, obj.inertial.mass * 9.81]);
        let c = obj.inertial.com;
        let want_m = [c[1] * want[2] - c[2] * want[1], c[2] * want[0] - c[0] * want[2], c[0] * want[1] - c[1] * want[0]];
        for k in 0..3 {
            assert!((f[k] - want[k]).abs() < 1e-12, "force {f:?} vs {want:?}");
            assert!((m[k] - want_m[k]).abs() < 1e-12, "moment {m:?} vs {want_m:?}");
        }
    }
}

#[test]
fn passivity_rnea_has_skew_symmetric_mdot_minus_2c() {
    // C(q, q̇) from the passivity form: column i = RNEA(q, q̇, q̇_a = e_i,
    // q̈_a = 0, no gravity); Ṁ by central differences along q̇.
    let model = builtin();
    let params = model.nominal_params(&Float);
    let n = model.dof();
    let mut r = rng(4);
    let mut worst = 0.0f64;
    for _ in 0..30 {
        let q = random_state(&mut r, n, 3.0);
        let qd = random_state(&mut r, n, 1.5);
        let h = 1e-6;
        let qp: Vec<f64> = (0..n).map(|i| q[i] + h * qd[i]).collect();
        let qm: Vec<f64> = (0..n).map(|i| q[i] - h * qd[i]).collect();
        let (mp, mm) = (mass_matrix(&model, &qp), mass_matrix(&model, &qm));
        let mut c = vec![vec![0.0; n]; n];
        for i in 0..n {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            let col = rnea(&Float, &model, &params, &RneaInput { q: &q, qd: &qd, qd_aux: Some(&e), qdd: &vec![0.0; n], gravity: false }).tau;
            for k in 0..n {
                c[k][i] = col[k];
            }
        }
        let scale = (0..n).map(|i| mass_matrix(&model, &q)[i][i]).fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..n {
                let nij = (mp[i][j] - mm[i][j]) / (2.0 * h) - 2.0 * c[i][j];
                let nji = (mp[j][i] - mm[j][i]) / (2.0 * h) - 2.0 * c[j][i];
                worst = worst.max((nij + nji).abs() / scale);
            }
        }
    }
    eprintln!("max |N + Nᵀ| / max M_ii = {worst:e}");
    assert!(worst < 1e-7, "Ṁ − 2C is not skew-symmetric: {worst:e}");
}

/// Sample true parameters in the uncertainty box: vertices or interior.
fn sample_inertials(model: &Model, r: &mut impl Rng, vertex: bool) -> Vec<Inertial> {
    let pick = |r: &mut dyn rand::RngCore, iv: Interval| -> f64 {
        if vertex {
            if r.gen_bool(0.5) { iv.lo() } else { iv.hi() }
        } else {
            (iv.lo() + r.gen_range(0.0..=1.0) * (iv.hi() - iv.lo())).clamp(iv.lo(), iv.hi())
        }
    };
    model
        .bodies_box()
        .map(|b| Inertial {
            mass: pick(r, b.mass),
            com: std::array::from_fn(|k| pick(r, b.com.0[k])),
            // A symmetric sample (the box is symmetric): draw the upper triangle.
            inertia: {
                let mut m = [[0.0; 3]; 3];
                for i in 0..3 {
                    for j in i..3 {
                        m[i][j] = pick(r, b.inertia.0[i][j]);
                        m[j][i] = m[i][j];
                    }
                }
                m
            },
        })
        .collect()
}

#[test]
fn interval_rnea_encloses_float_rnea_at_sampled_parameters_and_states() {
    let model = builtin();
    let n = model.dof();
    let iparams = model.interval_params(&Intervals);
    let tally = Tally::new("interval_rnea");
    let mut r = rng(5);
    for box_no in 0..100 {
        // A box of states around a random centre, of random widths.
        let centre = [random_state(&mut r, n, 2.5), random_state(&mut r, n, 1.2), random_state(&mut r, n, 4.0)];
        let width = [r.gen_range(0.0..0.05), r.gen_range(0.0..0.1), r.gen_range(0.0..0.3)];
        let boxes: Vec<Vec<Interval>> = (0..3).map(|s| centre[s].iter().map(|&c| Interval::centered(c, width[s])).collect()).collect();
        let qa = Some(&boxes[1][..]);
        let out = rnea(&Intervals, &model, &iparams, &RneaInput { q: &boxes[0], qd: &boxes[1], qd_aux: if box_no % 2 == 0 { qa } else { None }, qdd: &boxes[2], gravity: true });
        let (ifo, imo) = out.contact.unwrap();
        for s in 0..100 {
            let vertex = s % 4 == 0;
            let inertials = sample_inertials(&model, &mut r, vertex);
            let params = Model::params_from(&Float, &inertials);
            let pt: Vec<Vec<f64>> = (0..3)
                .map(|k| {
                    boxes[k].iter().map(|iv| if vertex { if r.gen_bool(0.5) { iv.lo() } else { iv.hi() } } else { iv.lo() + r.gen_range(0.0..=1.0) * (iv.hi() - iv.lo()) }).map(|x| x.clamp(-1e9, 1e9)).collect()
                })
                .collect();
            let f = rnea(&Float, &model, &params, &RneaInput { q: &pt[0], qd: &pt[1], qd_aux: None, qdd: &pt[2], gravity: true });
            let (ff, fm) = f.contact.unwrap();
            let ok = (0..n).all(|j| out.tau[j].contains(f.tau[j])) && ifo.contains(ff) && imo.contains(fm);
            assert!(tally.check(ok), "interval RNEA missed a sample (box {box_no}, sample {s})");
        }
    }
    tally.finish(10_000);
}

#[test]
fn interval_mass_matrix_encloses_float_mass_matrix() {
    let model = builtin();
    let n = model.dof();
    let iparams = model.interval_params(&Intervals);
    let tally = Tally::new("interval_crba");
    let mut r = rng(6);
    for _ in 0..100 {
        let centre = random_state(&mut r, n, 2.5);
        let w = r.gen_range(0.0..0.1);
        let qb: Vec<Interval> = centre.iter().map(|&c| Interval::centered(c, w)).collect();
        let im = crba(&Intervals, &model, &iparams, &qb);
        for s in 0..100 {
            let inertials = sample_inertials(&model, &mut r, s % 4 == 0);
            let params = Model::params_from(&Float, &inertials);
            let q: Vec<f64> = qb.iter().map(|iv| iv.lo() + r.gen_range(0.0..=1.0) * (iv.hi() - iv.lo())).collect();
            let m = crba(&Float, &model, &params, &q);
            let ok = (0..n).all(|i| (0..n).all(|j| im[i][j].contains(m[i][j])));
            assert!(tally.check(ok));
        }
    }
    tally.finish(10_000);
}

/// One forward kinematics for several parameter sets gives, bit for bit, what
/// each set's own RNEA gives (intervals and floats; models that differ in
/// armature and damping), and models with other kinematics are refused.
#[test]
fn shared_kinematics_rnea_equals_each_rnea_alone() {
    use waitr::dynamics::rnea_shared_kinematics;
    let model = builtin();
    let mut bare = model.clone();
    for j in &mut bare.joints {
        j.armature = 0.0;
        j.damping = 0.0;
    }
    let n = model.dof();
    let (box_iv, nominal_iv) = (model.interval_params(&Intervals), model.nominal_params(&Intervals));
    let nominal_f = model.nominal_params(&Float);
    let same = |a: &Interval, b: &Interval| a.lo().to_bits() == b.lo().to_bits() && a.hi().to_bits() == b.hi().to_bits();
    let mut r = rng(7);
    let mut checked = 0;
    for _ in 0..200 {
        let (q, qd, qa, qdd) = (random_state(&mut r, n, 3.0), random_state(&mut r, n, 1.5), random_state(&mut r, n, 1.5), random_state(&mut r, n, 2.0));
        let pt = |v: &[f64]| -> Vec<Interval> { v.iter().map(|&x| Interval::point(x)).collect() };
        let (iq, iqd, iqa, iqdd) = (pt(&q), pt(&qd), pt(&qa), pt(&qdd));
        let input = RneaInput { q: &iq, qd: &iqd, qd_aux: Some(&iqa), qdd: &iqdd, gravity: true };
        let runs = [(&bare, box_iv.as_slice()), (&model, nominal_iv.as_slice()), (&model, box_iv.as_slice())];
        let shared = rnea_shared_kinematics(&Intervals, &runs, &input);
        for ((m, p), out) in runs.iter().zip(&shared) {
            let alone = rnea(&Intervals, m, p, &input);
            assert!(alone.tau.iter().zip(&out.tau).all(|(a, b)| same(a, b)));
            let (fa, ma) = alone.contact.as_ref().expect("object");
            let (fb, mb) = out.contact.as_ref().expect("object");
            assert!((0..3).all(|k| same(&fa.0[k], &fb.0[k]) && same(&ma.0[k], &mb.0[k])));
            checked += 1;
        }
        let input_f = RneaInput { q: &q, qd: &qd, qd_aux: Some(&qa), qdd: &qdd, gravity: true };
        let shared_f = rnea_shared_kinematics(&Float, &[(&bare, nominal_f.as_slice()), (&model, nominal_f.as_slice())], &input_f);
        for (m, out) in [&bare, &model].into_iter().zip(&shared_f) {
            let alone = rnea(&Float, m, &nominal_f, &input_f);
            assert!(alone.tau.iter().zip(&out.tau).all(|(a, b)| a.to_bits() == b.to_bits()));
            checked += 1;
        }
    }
    assert_eq!(checked, 200 * 5);
    let mut moved = model.clone();
    moved.joints[3].origin_translation[0] += 1e-3;
    let refused = std::panic::catch_unwind(|| rnea_shared_kinematics(&Float, &[(&model, nominal_f.as_slice()), (&moved, nominal_f.as_slice())], &RneaInput { q: &[0.0; 7], qd: &[0.0; 7], qd_aux: None, qdd: &[0.0; 7], gravity: true }));
    assert!(refused.is_err(), "models with other kinematics must be refused");
}

/// The PZ-RNEA as the reach sets run it (Taylor degree, reduction and
/// product cutoff of `ReachSettings::for_model`) encloses the float RNEA at
/// sampled points of its indeterminates and sampled true parameters: every
/// torque and the object's contact force and moment, from `rnea` and from
/// `object_wrench_and_rotations` (what the reach sets call). Each state is a PZ
/// correlated through the plan parameters `k` (shared by `q`, `q̇` and
/// `q̈`) plus an error indeterminate of its own, with a separate `q̇_a` on
/// half of the sets; the PZ is sliced at the sampled point (`Pz::slice`,
/// sound) and its enclosing interval must contain the float value.
#[test]
fn pz_rnea_encloses_float_rnea_at_sampled_points_and_parameters() {
    use waitr::pz::{IndetId, Pz, TaylorOptions};
    use waitr::spatial::Pzs;
    let model = builtin();
    let n = model.dof();
    let s = waitr::reach::ReachSettings::for_model(&model);
    let taylor = TaylorOptions { degree: s.taylor_degree, ..TaylorOptions::default() };
    let alg = Pzs { sin: taylor, cos: taylor, reduce: Some(s.reduce), cutoff: s.cutoff };
    let pparams = model.interval_params(&alg);
    let tally = Tally::new("pz_rnea");
    let mut r = rng(9);
    for set_no in 0..48 {
        let centre = [random_state(&mut r, n, 2.5), random_state(&mut r, n, 1.2), random_state(&mut r, n, 4.0), random_state(&mut r, n, 1.2)];
        // Per joint and signal (q, q̇, q̈, q̇_a): a k-term and an error term
        // of its own (any distinct indeterminate serves; q̇_a's is a time one).
        let widths: Vec<[f64; 2]> = (0..4).map(|_| [r.gen_range(0.0..0.05), r.gen_range(0.0..0.02)]).collect();
        let err_id = [IndetId::tracking_pos, IndetId::tracking_vel, IndetId::tracking_acc, IndetId::time];
        let signal = |s: usize, j: usize| -> Pz<1> {
            Pz::scalar_linear(centre[s][j], widths[s][0], IndetId::k(j)).add(&Pz::scalar_linear(0.0, widths[s][1], err_id[s](j)))
        };
        let pz: Vec<Vec<Pz<1>>> = (0..4).map(|s| (0..n).map(|j| signal(s, j)).collect()).collect();
        let with_aux = set_no % 2 == 0;
        let input = RneaInput { q: &pz[0], qd: &pz[1], qd_aux: with_aux.then_some(&pz[3][..]), qdd: &pz[2], gravity: true };
        let out = rnea(&alg, &model, &pparams, &input);
        let (pf, pm) = out.contact.as_ref().expect("the built-in model has an object");
        // What the reach sets call: the object's wrench alone.
        let ((of, om), _) = waitr::dynamics::object_wrench_and_rotations(&alg, &model, &pparams, &input);
        for sample in 0..60 {
            let vertex = sample % 4 == 0;
            let mut unit = || if vertex { if r.gen_bool(0.5) { -1.0 } else { 1.0 } } else { r.gen_range(-1.0..=1.0) };
            let k: Vec<f64> = (0..n).map(|_| unit()).collect();
            let e: Vec<Vec<f64>> = (0..4).map(|_| (0..n).map(|_| unit()).collect()).collect();
            let mut values: Vec<(IndetId, f64)> = (0..n).map(|j| (IndetId::k(j), k[j])).collect();
            for j in 0..n {
                values.extend((0..4).map(|s| (err_id[s](j), e[s][j])));
            }
            let at = |s: usize| -> Vec<f64> { (0..n).map(|j| centre[s][j] + widths[s][0] * k[j] + widths[s][1] * e[s][j]).collect() };
            let (q, qd, qdd, qa) = (at(0), at(1), at(2), at(3));
            let params = Model::params_from(&Float, &sample_inertials(&model, &mut r, vertex));
            let f = rnea(&Float, &model, &params, &RneaInput { q: &q, qd: &qd, qd_aux: with_aux.then_some(&qa[..]), qdd: &qdd, gravity: true });
            let (ff, fm) = f.contact.unwrap();
            let sliced = |p: &Pz<1>| p.slice(&values).expect("values in [-1, 1]").to_interval();
            let sliced3 = |p: &Pz<3>| p.slice(&values).expect("values in [-1, 1]").interval();
            let (sf, sm, wf, wm) = (sliced3(pf), sliced3(pm), sliced3(&of), sliced3(&om));
            let ok = (0..n).all(|j| sliced(&out.tau[j]).contains(f.tau[j])) && (0..3).all(|c| sf[c].contains(ff[c]) && sm[c].contains(fm[c]) && wf[c].contains(ff[c]) && wm[c].contains(fm[c]));
            assert!(tally.check(ok), "PZ-RNEA missed a sample (set {set_no}, sample {sample})");
        }
    }
    tally.finish(48 * 60);
}
