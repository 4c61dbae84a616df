//! The controller's guarantees on the true closed loop, the certified
//! eigenvalue bounds against sampled mass matrices, and the embedded
//! certificate against a fresh computation.

mod common;

use common::{c_norm, coordinate_descent, rng, sample_true, Tally};
use rand::Rng;
use rayon::prelude::*;
use waitr::control::{Gains, MismatchBound, RobustController, TrackingBounds};
use waitr::dynamics::{certify_eigen_bounds, crba, eigen_bounds_cached, rnea, CacheStatus, EigenBoundOptions, RneaInput};
use waitr::interval::{IVec3, Interval};
use waitr::model::{builtin, Inertial, Model};
use waitr::sim::simulate_chain;
use waitr::spatial::{Float, Intervals};
use waitr::trajectory::{DesiredState, ExactPlan, Plan, PlanEnclosure, PlanSettings};


fn eig_range(m: &[Vec<f64>]) -> (f64, f64) {
    let a = faer::Mat::<f64>::from_fn(m.len(), m.len(), |i, j| m[i][j]);
    let ev = a.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    (ev.iter().cloned().fold(f64::MAX, f64::min), ev.iter().cloned().fold(f64::MIN, f64::max))
}

/// `½ xᵀ M x` (`V(r)` for `x = r`).
fn half_quad(m: &[Vec<f64>], x: &[f64]) -> f64 {
    0.5 * (0..x.len()).map(|i| (0..x.len()).map(|j| x[i] * m[i][j] * x[j]).sum::<f64>()).sum::<f64>()
}

/// The unit eigenvector of `M`'s smallest eigenvalue (faer's sign).
fn weakest_eigenvector(m: &[Vec<f64>]) -> Vec<f64> {
    let eig = faer::Mat::<f64>::from_fn(m.len(), m.len(), |i, j| m[i][j]).self_adjoint_eigen(faer::Side::Lower).unwrap();
    (0..m.len()).map(|i| eig.U()[(i, 0)]).collect()
}

fn random_q(model: &Model, r: &mut impl Rng) -> Vec<f64> {
    model
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = j.position_limit.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
            if r.gen_bool(0.2) { if r.gen_bool(0.5) { lo } else { hi } } else { r.gen_range(lo..hi) }
        })
        .collect()
}

#[test]
fn eigen_bound_holds_at_sampled_configurations_and_parameters() {
    let model = builtin();
    let (bound, status) = eigen_bounds_cached(&model, None, &EigenBoundOptions::default()).unwrap();
    assert_eq!(status, CacheStatus::Builtin);
    let tally = Tally::new("eigen_bound");
    let mut r = rng(21);
    let (mut lo_seen, mut hi_seen) = (f64::MAX, f64::MIN);
    for s in 0..10_000 {
        let q = random_q(&model, &mut r);
        let p = Model::params_from(&Float, &sample_true(&model, &mut r, s % 3 == 0));
        let (lo, hi) = eig_range(&crba(&Float, &model, &p, &q));
        lo_seen = lo_seen.min(lo);
        hi_seen = hi_seen.max(hi);
        assert!(tally.check(lo >= bound.sigma_m && hi <= bound.sigma_max), "λ ∈ [{lo}, {hi}] outside [{}, {}]", bound.sigma_m, bound.sigma_max);
    }
    tally.finish(10_000);
    // Within a few percent of what sampling sees, and the paper's sampled
    // constant 8.0386 is not a lower bound for this model.
    assert!(bound.sigma_m >= 0.97 * lo_seen, "σ_m = {} far below the sampled {lo_seen}", bound.sigma_m);
    // Local search (coordinate descent with shrinking steps) from the best
    // sample, at the parameter vertex with every mass and inertia low.
    let low: Vec<Inertial> = model.bodies_nominal().zip(model.bodies_box()).map(|(n, b)| {
        let f = b.mass.lo() / n.mass;
        Inertial { mass: n.mass * f, com: n.com, inertia: n.inertia.map(|row| row.map(|x| x * f)) }
    }).collect();
    let p_low = Model::params_from(&Float, &low);
    let lam = |q: &[f64]| eig_range(&crba(&Float, &model, &p_low, q)).0;
    let mut best_q = random_q(&model, &mut r);
    let mut best = lam(&best_q);
    for _ in 0..2000 {
        let q = random_q(&model, &mut r);
        let l = lam(&q);
        if l < best {
            best = l;
            best_q = q;
        }
    }
    let clamp = |d: usize, x: f64| match model.joints[d].position_limit {
        Some((lo, hi)) => x.clamp(lo, hi),
        None => x,
    };
    let (_, best) = coordinate_descent(best_q, best, 0.5, 1e-4, 1..model.dof(), clamp, lam);
    assert!(best >= bound.sigma_m, "local search went below the certified bound: {best}");
    assert!(best < 8.0386, "expected a configuration below the published 8.0386, found {best}");
    eprintln!("eigen bound: σ_m = {} ≤ sampled {lo_seen} (local search {best}); σ_M = {} ≥ sampled {hi_seen}", bound.sigma_m, bound.sigma_max);
}

/// The eigenvalue bounds at general members of the parameter box, not only
/// scalings of the nominal inertias: every mass, centre-of-mass and inertia
/// entry drawn on its own in its interval (a third of them at an end, the
/// inertia kept symmetric), kept if the body is physically consistent
/// (`½ tr(I) 1 − I` positive semidefinite, which gives a positive definite
/// `I` with the triangle inequalities); at random configurations
/// `σ_m ≤ λ_min(M)` and `λ_max(M) ≤ σ_M`.
#[test]
fn eigen_bound_holds_at_general_physical_members_of_the_box() {
    let model = builtin();
    let (bound, _) = eigen_bounds_cached(&model, None, &EigenBoundOptions::default()).unwrap();
    let tally = Tally::new("eigen_bound_general");
    let mut r = rng(22);
    let (mut rejected, mut lo_seen) = (0, f64::MAX);
    let mut checked = 0;
    while checked < 5_000 {
        let members: Vec<Inertial> = model
            .bodies_box()
            .map(|b| {
                let mut inertia = [[0.0; 3]; 3];
                for i in 0..3 {
                    for j in i..3 {
                        inertia[i][j] = member_of(&mut r, b.inertia.0[i][j], 0.3);
                        inertia[j][i] = inertia[i][j];
                    }
                }
                Inertial { mass: member_of(&mut r, b.mass, 0.3), com: std::array::from_fn(|k| member_of(&mut r, b.com.0[k], 0.3)), inertia }
            })
            .collect();
        let physical = members.iter().all(|m| {
            let half_trace = 0.5 * (m.inertia[0][0] + m.inertia[1][1] + m.inertia[2][2]);
            let sigma = faer::Mat::<f64>::from_fn(3, 3, |i, j| if i == j { half_trace } else { 0.0 } - m.inertia[i][j]);
            m.mass > 0.0 && sigma.self_adjoint_eigenvalues(faer::Side::Lower).unwrap().iter().all(|&e| e >= 0.0)
        });
        if !physical {
            rejected += 1;
            continue;
        }
        let q = random_q(&model, &mut r);
        let (lo, hi) = eig_range(&crba(&Float, &model, &Model::params_from(&Float, &members), &q));
        lo_seen = lo_seen.min(lo);
        assert!(tally.check(lo >= bound.sigma_m && hi <= bound.sigma_max), "λ ∈ [{lo}, {hi}] outside [{}, {}]", bound.sigma_m, bound.sigma_max);
        checked += 1;
    }
    tally.finish(5_000);
    eprintln!("eigen bound at general members: smallest λ_min {lo_seen} against σ_m = {}; {rejected} draws not physical", bound.sigma_m);
    // The samples come near the bound (a σ_m 1 % too high would fail).
    assert!(lo_seen < 1.01 * bound.sigma_m, "the smallest sampled λ_min {lo_seen} is far above σ_m = {}", bound.sigma_m);
}

#[test]
fn eigen_bound_embedded_certificate_matches_a_fresh_computation() {
    let model = builtin();
    let fresh = certify_eigen_bounds(&model, &EigenBoundOptions::default());
    let (cached, status) = eigen_bounds_cached(&model, None, &EigenBoundOptions::default()).unwrap();
    assert_eq!(status, CacheStatus::Builtin, "the embedded certificate's digest must match the built-in model (rerun certify-model --write)");
    assert_eq!(fresh.sigma_m, cached.sigma_m);
    assert_eq!(fresh.sigma_max, cached.sigma_max);
}

#[test]
fn eigen_bound_without_armature_is_still_sound() {
    // No armature: the structural bound is 0, the search must not claim more
    // than sampling shows.
    let model = waitr::model::builtin_with(Some(vec![0.0; 7])).unwrap();
    let b = certify_eigen_bounds(&model, &EigenBoundOptions { max_boxes: 500, ..EigenBoundOptions::default() });
    let mut r = rng(5);
    let p = model.nominal_params(&Float);
    for _ in 0..2000 {
        let q = random_q(&model, &mut r);
        let (lo, hi) = eig_range(&crba(&Float, &model, &p, &q));
        assert!(lo >= b.sigma_m && hi <= b.sigma_max, "λ ∈ [{lo}, {hi}] vs [{}, {}]", b.sigma_m, b.sigma_max);
    }
    assert!(b.sigma_m <= 1e-3);
}

#[test]
fn control_tracking_bounds_defaults() {
    let t = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    assert!(t.eps >= (2.0f64 * 0.01 / 8.03).sqrt() && t.eps < 0.04991);
    assert!((t.eps_p - t.eps / 5.0).abs() < 1e-15 && t.eps_p >= t.eps / 5.0);
    assert!(t.eps_v >= 2.0 * t.eps);
    assert!(TrackingBounds::new(Gains { k_r: 0.0, ..Gains::default() }, 8.0, 9.0).is_err());
    assert!(TrackingBounds::new(Gains::default(), 9.0, 8.0).is_err());
}


#[test]
fn control_closed_loop_stays_within_tracking_input_and_acceleration_bounds() {
    let model = builtin();
    let n = model.dof();
    let (bound, _) = eigen_bounds_cached(&model, None, &EigenBoundOptions::default()).unwrap();
    let tb = TrackingBounds::new(Gains::default(), bound.sigma_m, bound.sigma_max).unwrap();
    let ctrl = RobustController::new(&model, tb);
    let settings = PlanSettings::for_joints(n);
    let rollouts = 200usize;
    let results: Vec<(usize, f64, f64, f64, f64, f64)> = (0..rollouts)
        .into_par_iter()
        .map(|i| {
            let mut r = rng(1000 + i as u64);
            let truth = sample_true(&model, &mut r, i % 2 == 0);
            let tp = Model::params_from(&Float, &truth);
            // A chain of 2 plans from rest, each with a random k; the second
            // starts from the first's desired state at t_p and runs to rest.
            let mut start = DesiredState::at_rest(random_q(&model, &mut r).iter().map(|x| x.clamp(-2.0, 2.0)).collect());
            let mut plans = Vec::new();
            for _ in 0..2 {
                let k: Vec<f64> = (0..n).map(|_| if r.gen_bool(0.3) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect();
                let plan = Plan::new(start.clone(), k, &settings);
                let (q, qd, qdd) = plan.eval(settings.t_p);
                start = DesiredState { q, qd, qdd };
                plans.push(plan);
            }
            let (mut steps, mut worst_e, mut worst_ed, mut worst_u, mut worst_a, mut worst_v) = (0usize, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
            simulate_chain(&ctrl, &tp, &plans, settings.t_p, 2e-3, |s| {
                steps += 1;
                // V(r) = ½ rᵀ M(q; Δ*) r itself, against the level it is proved below.
                let rv: Vec<f64> = (0..n).map(|j| (s.qd_des[j] - s.qd[j]) + tb.gains.k_r * (s.q_des[j] - s.q[j])).collect();
                let m = crba(&Float, &model, &tp, &s.q);
                worst_v = worst_v.max(half_quad(&m, &rv) / tb.checked_level());
                let cn = c_norm(&model, &tp, &s.q, &s.qd);
                let acc_bound = tb.acceleration_deviation(s.rho_norm, cn);
                let u_bound = tb.robust_input_bound(s.rho_norm);
                let tau_nom_gap = s.lambda; // |u_j − τ_nom,j| ≤ λ
                for j in 0..n {
                    worst_e = worst_e.max((s.q_des[j] - s.q[j]).abs() / tb.eps_p);
                    worst_ed = worst_ed.max((s.qd_des[j] - s.qd[j]).abs() / tb.eps_v);
                    worst_a = worst_a.max((s.qdd[j] - s.qdd_des[j]).abs() / acc_bound);
                }
                worst_u = worst_u.max(tau_nom_gap / u_bound);
            })
            .unwrap();
            (steps, worst_e, worst_ed, worst_u, worst_a, worst_v)
        })
        .collect();
    let steps: usize = results.iter().map(|r| r.0).sum();
    let max = |k: usize| results.iter().map(|r| [r.1, r.2, r.3, r.4, r.5][k]).fold(0.0, f64::max);
    eprintln!(
        "closed loop: {rollouts} rollouts, {steps} steps; worst |e|/ε_p = {:.4}, |ė|/ε_v = {:.4}, λ/bound = {:.4}, |q̈ − q̈_d|/bound = {:.4}, V/V_L = {:.4}",
        max(0), max(1), max(2), max(3), max(4)
    );
    assert!(max(4) <= 1.0, "V above the checked level V_L");
    assert!(steps >= rollouts * 1000, "too few steps checked: {steps}");
    assert!(max(0) <= 1.0, "position tracking error above ε_p");
    assert!(max(1) <= 1.0, "velocity tracking error above ε_v");
    assert!(max(2) <= 1.0, "robust input above its bound");
    assert!(max(3) <= 1.0, "acceleration deviation above its bound");
}

/// `resting_input_bound` against the controller holding a pose: desired at
/// rest at a random `q_d`, the true state anywhere the invariant set allows
/// (`e` in the `ε_p` box, `V(r) = ½ rᵀ M(q; Δ*) r ≤ V_M` with sampled true
/// parameters, a third of the samples on `V = V_M` along `M`'s weakest
/// eigenvector, where the controller's `h < 0` and the robust term is
/// largest); every `|u_j|` the controller applies stays under the bound.
#[test]
fn control_resting_input_bound_covers_the_controller_holding_a_pose() {
    use waitr::control::resting_input_bound;
    let model = builtin();
    let n = model.dof();
    let tb = TrackingBounds::certified(&model).unwrap();
    let ctrl = RobustController::new(&model, tb);
    let mismatch = MismatchBound::new(&model);
    let zero = vec![0.0; n];
    let tally = Tally::new("resting_input_bound");
    let per_pose: Vec<(f64, usize, f64)> = (0..200u64)
        .into_par_iter()
        .map(|pose| {
            let mut r = rng(7_000 + pose);
            let q_d: Vec<f64> = random_q(&model, &mut r);
            let bound = resting_input_bound(&model, &tb, &mismatch, &q_d);
            let (mut worst, mut beyond_rho, mut extra_used): (f64, usize, f64) = (0.0, 0, 0.0);
            for s in 0..60 {
                let e: Vec<f64> = (0..n).map(|_| if r.gen_bool(0.3) { [-1.0, 1.0][r.gen_range(0..2)] * tb.eps_p } else { r.gen_range(-tb.eps_p..tb.eps_p) }).collect();
                let q: Vec<f64> = (0..n).map(|j| q_d[j] - e[j]).collect();
                let truth = Model::params_from(&Float, &sample_true(&model, &mut r, s % 2 == 0));
                let m = crba(&Float, &model, &truth, &q);
                let dir: Vec<f64> = if s % 3 == 0 {
                    let weakest = weakest_eigenvector(&m);
                    let sign = if r.gen_bool(0.5) { 1.0 } else { -1.0 };
                    weakest.iter().map(|x| sign * x).collect()
                } else {
                    (0..n).map(|_| r.gen_range(-1.0..1.0)).collect()
                };
                // Scale r so that V(r) = level · V_M (slightly inside: the
                // invariance is of the exact V, the scale is computed in floats).
                let quad = 2.0 * half_quad(&m, &dir);
                let level = if s % 3 == 0 { 1.0 - 1e-9 } else { r.gen_range(0.0..1.0) };
                let scale = (2.0 * tb.gains.v_m * level / quad).sqrt();
                let rv: Vec<f64> = dir.iter().map(|d| d * scale).collect();
                // r = ė + K_r e with ė = q̇_d − q̇ = −q̇.
                let qd: Vec<f64> = (0..n).map(|j| -(rv[j] - tb.gains.k_r * e[j])).collect();
                assert!(qd.iter().all(|x| x.abs() <= tb.eps_v), "sampled velocity error outside ε_v");
                let out = ctrl.control(&q, &qd, &q_d, &zero, &zero);
                assert!(out.rounding_ok);
                // λ ≤ ‖ρ‖ + robust_extra; above ‖ρ‖ only where h < 0.
                assert!(out.lambda <= tb.robust_input_bound(out.rho_norm), "λ = {} above its bound", out.lambda);
                if out.lambda > out.rho_norm {
                    beyond_rho += 1;
                    extra_used = extra_used.max((out.lambda - out.rho_norm) / tb.robust_extra);
                }
                for j in 0..n {
                    worst = worst.max(out.u[j].abs() / bound[j]);
                    assert!(tally.check(out.u[j].abs() <= bound[j]), "pose {pose}, sample {s}, joint {j}: |u| = {} above the bound {}", out.u[j].abs(), bound[j]);
                }
            }
            (worst, beyond_rho, extra_used)
        })
        .collect();
    tally.finish(200 * 60 * n);
    let worst = per_pose.iter().map(|p| p.0).fold(0.0, f64::max);
    let beyond: usize = per_pose.iter().map(|p| p.1).sum();
    let extra_used = per_pose.iter().map(|p| p.2).fold(0.0, f64::max);
    eprintln!("resting input: worst |u_j| / bound = {worst:.4}; λ > ‖ρ‖ in {beyond} of 12000 states, using up to {extra_used:.3} of robust_extra");
    // The second term of the robust bound is exercised (h < 0 happens).
    assert!(beyond > 0, "no sampled state had h < 0");
    // The bound is not vacuous: somewhere the controller comes close to it.
    assert!(worst > 0.8, "the bound is far above every applied input (worst ratio {worst})");
}

/// A state `(q, q̇, q̇_a, q̈_a)` drawn from joint limits and rates up to 2.
fn random_state(model: &Model, r: &mut impl Rng) -> [Vec<f64>; 4] {
    let n = model.dof();
    let mut rates = || (0..n).map(|_| r.gen_range(-2.0..2.0)).collect::<Vec<f64>>();
    let (qd, qd_a, qdd_a) = (rates(), rates(), rates());
    [random_q(model, r), qd, qd_a, qdd_a]
}

/// A float of `iv`: one of its ends with probability `p_end` (each end
/// alike), else uniformly inside.
fn member_of(r: &mut impl Rng, iv: Interval, p_end: f64) -> f64 {
    let t: f64 = if r.gen_bool(p_end) { if r.gen_bool(0.5) { 0.0 } else { 1.0 } } else { r.gen_range(0.0..1.0) };
    (iv.lo() + t * (iv.hi() - iv.lo())).clamp(iv.lo(), iv.hi())
}

/// True parameters anywhere in the box, entry by entry (each at an end with
/// probability 0.3, else inside; inertia kept symmetric): the deviation route
/// holds for every member of the box, physical or not.
fn sample_box_member(model: &Model, r: &mut impl Rng) -> Vec<waitr::model::BodyParams<waitr::spatial::Intervals>> {
    let mut pick = |iv: Interval| Interval::point(member_of(r, iv, 0.3));
    model
        .bodies_box()
        .map(|b| {
            let mut inertia = b.inertia;
            for i in 0..3 {
                for j in i..3 {
                    let both = b.inertia.0[i][j].intersection(b.inertia.0[j][i]).expect("a symmetric inertia box");
                    let x = pick(both);
                    inertia.0[i][j] = x;
                    inertia.0[j][i] = x;
                }
            }
            waitr::model::BodyParams { mass: pick(b.mass), com: IVec3(b.com.0.map(&mut pick)), inertia }
        })
        .collect()
}

/// The builtin model with the centres of mass of three links uncertain by
/// ±2 mm per axis: the mismatch bound then takes its fallback route.
fn model_with_uncertain_com() -> Model {
    let mut m = builtin();
    for j in [1, 3, 5] {
        let c = &mut m.joints[j].uncertainty.com;
        c.0 = c.0.map(|x| x + Interval::new(-0.002, 0.002).unwrap());
    }
    m
}

/// Premise (P) of `proofs/control_mismatch.md` broken: three links' centre
/// of mass boxes are points 3 cm off the nominal centres, so the deviation
/// route would miss the moment of the shift and the fallback must be taken.
fn model_with_com_box_off_nominal() -> Model {
    let mut m = builtin();
    for j in [1, 3, 5] {
        let c = &mut m.joints[j].uncertainty.com;
        c.0 = c.0.map(|x| Interval::point(x.mid() + 0.03));
    }
    m
}

/// (M2)–(M3) of `proofs/control_mismatch.md` directly, and with them (M1)
/// for the linear route: at sampled point states, the exact torque of
/// sampled true parameters (enclosed by the interval RNEA at those point
/// parameters) differs from the float nominal torque the controller applies
/// by at most `ρ_j`, for the linear route (the builtin model) and the
/// fallback (uncertain centres of mass, and point centre-of-mass boxes off
/// the nominal ones, which premise (P) sends to the fallback). The largest
/// ratio must exceed 0.5 (it is about 0.999), so a bound that lost a term
/// would fail.
#[test]
fn control_mismatch_bound_contains_the_true_mismatch_of_sampled_parameters() {
    for (name, seed, model) in [("linear", 71, builtin()), ("fallback", 72, model_with_uncertain_com()), ("point boxes off the nominal", 76, model_with_com_box_off_nominal())] {
        let mismatch = MismatchBound::new(&model);
        let nominal = model.nominal_params(&Float);
        let tally = Tally::new("control_mismatch");
        let mut r = rng(seed);
        let mut worst: f64 = 0.0;
        for _ in 0..150 {
            let [q, qd, qa, qdd] = random_state(&model, &mut r);
            let pt = |v: &[f64]| v.iter().map(|&x| Interval::point(x)).collect::<Vec<_>>();
            let (iq, iqd, iqa, iqdd) = (pt(&q), pt(&qd), pt(&qa), pt(&qdd));
            let rho = mismatch.rho(&iq, &iqd, &iqa, &iqdd);
            let tau_nom = rnea(&Float, &model, &nominal, &RneaInput { q: &q, qd: &qd, qd_aux: Some(&qa), qdd: &qdd, gravity: true }).tau;
            for _ in 0..20 {
                let truth = sample_box_member(&model, &mut r);
                let exact = rnea(&Intervals, &model, &truth, &RneaInput { q: &iq, qd: &iqd, qd_aux: Some(&iqa), qdd: &iqdd, gravity: true }).tau;
                for j in 0..model.dof() {
                    let w = (exact[j] - Interval::point(tau_nom[j])).mag();
                    tally.check(w <= rho[j]);
                    worst = worst.max(w / rho[j]);
                }
            }
        }
        tally.finish(150 * 20 * 7);
        eprintln!("control_mismatch ({name}): the largest sampled mismatch is {worst:.3} of ρ");
        assert!(worst > 0.5, "{name}: the sampled mismatch reaches only {worst:.3} of ρ");
    }
}

/// (M4) directly: `ρ` at a point of a state box is at most `ρ` over the box,
/// joint by joint, for boxes of widths up to 0.05 and points at their
/// corners and inside (linear route and fallback).
#[test]
fn control_mismatch_bound_is_monotone_in_the_state_box() {
    for (seed, model) in [(73, builtin()), (74, model_with_uncertain_com())] {
        let mismatch = MismatchBound::new(&model);
        let tally = Tally::new("control_mismatch_monotone");
        let mut r = rng(seed);
        for _ in 0..60 {
            let centre = random_state(&model, &mut r);
            let width: f64 = if r.gen_bool(0.2) { 0.0 } else { r.gen_range(0.0..0.05) };
            let boxes: Vec<Vec<Interval>> = centre.iter().map(|v| v.iter().map(|&x| Interval::new(x - width, x + width).unwrap()).collect()).collect();
            let over_box = mismatch.rho(&boxes[0], &boxes[1], &boxes[2], &boxes[3]);
            for _ in 0..10 {
                let point: Vec<Vec<Interval>> = boxes
                    .iter()
                    .map(|b| {
                        b.iter().map(|&iv| Interval::point(member_of(&mut r, iv, 0.4))).collect()
                    })
                    .collect();
                let at_point = mismatch.rho(&point[0], &point[1], &point[2], &point[3]);
                for j in 0..model.dof() {
                    tally.check(at_point[j] <= over_box[j]);
                }
            }
        }
        tally.finish(60 * 10 * 7);
    }
}

/// The interval Cholesky lemma of `proofs/eigen_bound.md` on its own: on
/// random symmetric interval matrices (sizes 1–8, centres `B Bᵀ + δ I` of
/// any conditioning, radii from tiny to wide), whenever
/// `interval_cholesky_succeeds` says yes, sampled symmetric members (a third
/// of their entries at an end) are positive definite; and no matrix with a
/// sampled member that is clearly indefinite is accepted. The cases must
/// include both answers and members that are indefinite.
#[test]
fn eigen_bound_interval_cholesky_success_implies_every_member_is_positive_definite() {
    use waitr::dynamics::interval_cholesky_succeeds;
    let tally = Tally::new("interval_cholesky");
    let mut r = rng(75);
    let (mut accepted, mut rejected, mut indefinite_members) = (0, 0, 0);
    for _ in 0..3000 {
        let n = r.gen_range(1..=8);
        let b: Vec<Vec<f64>> = (0..n).map(|_| (0..n).map(|_| r.gen_range(-1.0..1.0)).collect()).collect();
        let delta = 10f64.powf(r.gen_range(-6.0..0.0));
        let centre: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| (0..n).map(|k| b[i][k] * b[j][k]).sum::<f64>() + if i == j { delta } else { 0.0 }).collect()).collect();
        // Radii from far below the smallest eigenvalue of the centre (at
        // least `δ`) to far above it.
        let scale = delta * 10f64.powf(r.gen_range(-3.0..1.5));
        let mut rad = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i..n {
                rad[i][j] = scale * r.gen_range(0.0..1.0);
                rad[j][i] = rad[i][j];
            }
        }
        let a: Vec<Vec<Interval>> = (0..n).map(|i| (0..n).map(|j| Interval::new(centre[i][j] - rad[i][j], centre[i][j] + rad[i][j]).unwrap()).collect()).collect();
        let ok = interval_cholesky_succeeds(&a);
        if ok { accepted += 1 } else { rejected += 1 }
        for _ in 0..10 {
            let mut m = vec![vec![0.0; n]; n];
            for i in 0..n {
                for j in i..n {
                    m[i][j] = member_of(&mut r, a[i][j], 0.33);
                    m[j][i] = m[i][j];
                }
            }
            let (lmin, lmax) = eig_range(&m);
            // Float eigenvalues carry an error of a few ulps of the largest.
            let clearly_indefinite = lmin < -1e-12 * lmax.abs().max(1.0);
            indefinite_members += clearly_indefinite as usize;
            tally.check(!(ok && clearly_indefinite));
        }
    }
    tally.finish(30_000);
    eprintln!("interval Cholesky: {accepted} accepted, {rejected} rejected, {indefinite_members} indefinite members");
    assert!(accepted > 300 && rejected > 300 && indefinite_members > 100, "accepted {accepted}, rejected {rejected}, indefinite members {indefinite_members}");
}

/// Premise (H6) of `proofs/control_tracking.md`, the controller's run-time
/// check that its float evaluation still gives `V̇ ≤ α (level − V)`: at
/// sampled states with moving desired signals and `V(r)` from 0 to just
/// above `V_M` (a third along the weakest eigenvector of the true `M`,
/// where `h < 0`), the applied input passes it at `checked_level`. The check
/// has little room: at `V_M (1 − 10⁻⁹)` it must fail wherever the robust
/// term acts, and at the checked level it must fail for the nominal input
/// alone wherever `V̂` is near `V_M`. Every `decrease_ok` also covers (H7) of
/// `proofs/control_input_bound.md`, the robust input within its bound.
#[test]
fn control_decrease_condition_holds_at_the_checked_level_and_not_below_v_m() {
    let model = builtin();
    let n = model.dof();
    let tb = TrackingBounds::certified(&model).unwrap();
    let ctrl = RobustController::new(&model, tb);
    let tally = Tally::new("control_decrease_condition");
    let counts: Vec<(usize, usize, usize, usize, f64)> = (0..100u64)
        .into_par_iter()
        .map(|seed| {
            let mut r = rng(8_000 + seed);
            let (mut acting, mut failed_below, mut near, mut failed_nominal, mut input_ratio) = (0, 0, 0, 0, 0.0f64);
            for s in 0..40 {
                let q_d = random_q(&model, &mut r);
                let qd_d: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
                let qdd_d: Vec<f64> = (0..n).map(|_| r.gen_range(-2.0..2.0)).collect();
                let e: Vec<f64> = (0..n).map(|_| r.gen_range(-tb.eps_p..tb.eps_p)).collect();
                let q: Vec<f64> = (0..n).map(|j| q_d[j] - e[j]).collect();
                let truth = Model::params_from(&Float, &sample_true(&model, &mut r, s % 2 == 0));
                let m = crba(&Float, &model, &truth, &q);
                let dir: Vec<f64> = if s % 3 == 0 {
                    weakest_eigenvector(&m)
                } else {
                    (0..n).map(|_| r.gen_range(-1.0..1.0)).collect()
                };
                let quad = 2.0 * half_quad(&m, &dir);
                let level = if s % 3 == 0 { 1.0 + 1e-10 } else { r.gen_range(0.0..1.0) };
                let scale = (2.0 * tb.gains.v_m * level / quad).sqrt();
                // r = ė + K_r e, so q̇ = q̇_d − (r − K_r e).
                let qd: Vec<f64> = (0..n).map(|j| qd_d[j] - (dir[j] * scale - tb.gains.k_r * e[j])).collect();
                let out = ctrl.control(&q, &qd, &q_d, &qd_d, &qdd_d);
                assert!(out.rounding_ok);
                assert!(tally.check(out.decrease_ok), "seed {seed}, sample {s}: the applied input misses the decrease condition");
                let v_norm = out.u.iter().zip(&out.tau_nom).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
                input_ratio = input_ratio.max(v_norm / tb.robust_input_bound(out.rho_norm));
                if out.lambda > 0.0 {
                    acting += 1;
                    let below = tb.gains.v_m * (1.0 - 1e-9);
                    failed_below += !ctrl.decrease_condition_holds(&q, &qd, &PlanEnclosure::points(&q_d, &qd_d, &qdd_d), out.rho_norm, &out.u, &out.tau_nom, below) as usize;
                }
                let r_norm2: f64 = out.r.iter().map(|x| x * x).sum();
                if 0.5 * tb.sigma_max * r_norm2 > 0.9 * tb.gains.v_m {
                    near += 1;
                    failed_nominal += !ctrl.decrease_condition_holds(&q, &qd, &PlanEnclosure::points(&q_d, &qd_d, &qdd_d), out.rho_norm, &out.tau_nom, &out.tau_nom, tb.checked_level()) as usize;
                }
            }
            (acting, failed_below, near, failed_nominal, input_ratio)
        })
        .collect();
    tally.finish(100 * 40);
    let sum = |f: fn(&(usize, usize, usize, usize, f64)) -> usize| counts.iter().map(f).sum::<usize>();
    let (acting, failed_below, near, failed_nominal) = (sum(|c| c.0), sum(|c| c.1), sum(|c| c.2), sum(|c| c.3));
    let input_ratio = counts.iter().map(|c| c.4).fold(0.0, f64::max);
    eprintln!("decrease condition: robust term acting at {acting} of 4000 states, all failing at V_M (1 − 1e-9): {failed_below}; nominal input alone near V_M: {failed_nominal} of {near} fail; ‖v‖ up to {input_ratio:.3} of its bound (1 − {:.1e})", 1.0 - input_ratio);
    // (H7), checked in every `decrease_ok` above, is not vacuous either.
    assert!(input_ratio > 0.5, "the robust input reaches only {input_ratio:.3} of robust_input_bound");
    assert!(acting > 1000 && failed_below == acting, "the check below V_M failed at {failed_below} of {acting} states where the robust term acts");
    assert!(near > 500 && failed_nominal == near, "without the robust term the check failed at only {failed_nominal} of {near} states near V_M");
}

/// Rollouts that start on the boundary of the invariant set: the true state
/// on the plan in position but off it in velocity, with `V(r) = ½ rᵀ M r`
/// just below `V_M` along the weakest eigenvector of the true `M` (the
/// largest `‖r‖` the set allows), where `h < 0` and the robust term works
/// hardest. Along two chained plans, `V` must stay at most `V_M` and the
/// tracking, robust-input and acceleration bounds must hold at every step.
#[test]
fn control_closed_loop_from_the_invariant_set_boundary_stays_within_its_bounds() {
    use waitr::sim::{chain_desired, integrate_step, Integrator};
    let model = builtin();
    let n = model.dof();
    let tb = TrackingBounds::certified(&model).unwrap();
    let ctrl = RobustController::new(&model, tb);
    let settings = PlanSettings::for_joints(n);
    let v_of = |tp: &[waitr::model::BodyParams<Float>], q: &[f64], rv: &[f64]| half_quad(&crba(&Float, &model, tp, q), rv);
    let rollouts = 64u64;
    let results: Vec<(usize, f64, [f64; 5])> = (0..rollouts)
        .into_par_iter()
        .map(|i| {
            let mut r = rng(1_500 + i);
            let tp = Model::params_from(&Float, &sample_true(&model, &mut r, i % 2 == 0));
            let mut start = DesiredState::at_rest(random_q(&model, &mut r).iter().map(|x| x.clamp(-2.0, 2.0)).collect());
            let mut plans = Vec::new();
            for _ in 0..2 {
                let k: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
                let plan = Plan::new(start.clone(), k, &settings);
                let (q, qd, qdd) = plan.eval(settings.t_p);
                start = DesiredState { q, qd, qdd };
                plans.push(plan);
            }
            let desired = |t: f64| chain_desired(&plans, settings.t_p, t);
            let (mut q, qd_des, _) = desired(0.0);
            // r = ė (e = 0) along the weakest eigenvector, V(r) = (1 − 1e-9) V_M.
            let m = crba(&Float, &model, &tp, &q);
            let sign = if r.gen_bool(0.5) { 1.0 } else { -1.0 };
            let dir: Vec<f64> = weakest_eigenvector(&m).iter().map(|x| sign * x).collect();
            let scale = (2.0 * tb.gains.v_m * (1.0 - 1e-9) / (2.0 * v_of(&tp, &q, &dir))).sqrt();
            let mut qd: Vec<f64> = (0..n).map(|j| qd_des[j] - scale * dir[j]).collect();
            let t_end = settings.t_p + settings.t_f;
            let dt = 2e-3;
            let (mut steps, mut first_level) = (0usize, f64::NAN);
            let mut worst = [0.0f64; 5];
            for s in 0..(t_end / dt).round() as usize {
                let st = integrate_step(Integrator::Rk4, &ctrl, &tp, &desired, None, s as f64 * dt, dt, &mut q, &mut qd).unwrap();
                let rv: Vec<f64> = (0..n).map(|j| (st.qd_des[j] - st.qd[j]) + tb.gains.k_r * (st.q_des[j] - st.q[j])).collect();
                let level = v_of(&tp, &st.q, &rv) / tb.gains.v_m;
                if s == 0 {
                    first_level = level;
                }
                let cn = c_norm(&model, &tp, &st.q, &st.qd);
                let ratios = [
                    level,
                    (0..n).map(|j| (st.q_des[j] - st.q[j]).abs()).fold(0.0, f64::max) / tb.eps_p,
                    (0..n).map(|j| (st.qd_des[j] - st.qd[j]).abs()).fold(0.0, f64::max) / tb.eps_v,
                    st.lambda / tb.robust_input_bound(st.rho_norm),
                    (0..n).map(|j| (st.qdd[j] - st.qdd_des[j]).abs()).fold(0.0, f64::max) / tb.acceleration_deviation(st.rho_norm, cn),
                ];
                for (w, x) in worst.iter_mut().zip(ratios) {
                    *w = w.max(x);
                }
                steps += 1;
            }
            (steps, first_level, worst)
        })
        .collect();
    let steps: usize = results.iter().map(|r| r.0).sum();
    let worst = |k: usize| results.iter().map(|r| r.2[k]).fold(0.0, f64::max);
    eprintln!(
        "closed loop from the boundary: {rollouts} rollouts, {steps} steps; worst V/V_M = {:.9}, |e|/ε_p = {:.4}, |ė|/ε_v = {:.4}, λ/bound = {:.4}, |q̈ − q̈_d|/bound = {:.4}",
        worst(0), worst(1), worst(2), worst(3), worst(4)
    );
    assert!(steps >= rollouts as usize * 1400, "too few steps checked: {steps}");
    // Every rollout starts on the boundary (the level is the exact float V
    // at the start, within rounding of 1 − 1e-9).
    assert!(results.iter().all(|r| (r.1 - 1.0).abs() < 1e-6), "a rollout did not start on the boundary");
    for (k, what) in ["V above V_M", "position error above ε_p", "velocity error above ε_v", "robust input above its bound", "acceleration deviation above its bound"].iter().enumerate() {
        assert!(worst(k) <= 1.0, "{what}: {}", worst(k));
    }
}

/// The strict float plan (`proofs/control_tracking.md`, "The float plan"):
/// the law is evaluated at `Plan::eval`, its premises are proved for the
/// exact plan, enclosed at the time (`ExactChain::at`). At states near and
/// just above `V_M` along the weakest eigenvector of the true `M`, on random
/// plans at random times, every checked call passes. The room that the
/// checked level leaves is needed: at the level of `LEVEL_INFLATION = 10⁻⁹`
/// (`V_M (1 + 10⁻¹⁰)`) the check over the enclosures fails at some of these
/// states, while at the float desired signals taken as exact it passes.
#[test]
fn control_checks_against_the_exact_plan_pass_at_the_checked_level_and_need_its_room() {
    use waitr::sim::ExactChain;
    let model = builtin();
    let n = model.dof();
    let tb = TrackingBounds::certified(&model).unwrap();
    let ctrl = RobustController::new(&model, tb);
    let settings = PlanSettings::for_joints(n);
    let old_level = tb.gains.v_m * (1.0 + 1e-10);
    let tally = Tally::new("control_exact_plan_checks");
    let counts: Vec<(usize, usize, usize, f64)> = (0..50u64)
        .into_par_iter()
        .map(|seed| {
            let mut r = rng(9_100 + seed);
            let (mut acting, mut failed_old, mut failed_old_points, mut widest) = (0, 0, 0, 0.0f64);
            for s in 0..40 {
                let start = DesiredState {
                    q: random_q(&model, &mut r).iter().map(|x| x.clamp(-2.5, 2.5)).collect(),
                    qd: (0..n).map(|_| r.gen_range(-1.0..1.0)).collect(),
                    qdd: (0..n).map(|_| r.gen_range(-2.0..2.0)).collect(),
                };
                let plan = Plan::new(start, (0..n).map(|_| r.gen_range(-1.0..1.0)).collect(), &settings);
                let steps = r.gen_range(0..2000usize);
                let t = steps as f64 * 1e-3;
                let exact = ExactChain::at(&ExactPlan::new(&plan), 0.0, steps, 1e-3);
                widest = exact.q.iter().chain(&exact.qd).map(|x| x.width()).fold(widest, f64::max);
                let (q_d, qd_d, qdd_d) = plan.eval(t);
                let truth = Model::params_from(&Float, &sample_true(&model, &mut r, s % 2 == 0));
                let q = q_d.clone();
                let m = crba(&Float, &model, &truth, &q);
                let dir = weakest_eigenvector(&m);
                let level = if s % 2 == 0 { 1.0 + r.gen_range(0.0..5e-8) } else { r.gen_range(0.9..1.0) };
                let scale = (2.0 * tb.gains.v_m * level / (2.0 * half_quad(&m, &dir))).sqrt();
                let qd: Vec<f64> = (0..n).map(|j| qd_d[j] - dir[j] * scale).collect();
                let out = ctrl.control_against(&q, &qd, &q_d, &qd_d, &qdd_d, &exact);
                assert!(tally.check(out.rounding_ok && out.decrease_ok), "seed {seed}, sample {s}: a checked call against the exact plan failed");
                if out.lambda > 0.0 {
                    acting += 1;
                    failed_old += !ctrl.decrease_condition_holds(&q, &qd, &exact, out.rho_norm, &out.u, &out.tau_nom, old_level) as usize;
                    failed_old_points += !ctrl.decrease_condition_holds(&q, &qd, &PlanEnclosure::points(&q_d, &qd_d, &qdd_d), out.rho_norm, &out.u, &out.tau_nom, old_level) as usize;
                }
            }
            (acting, failed_old, failed_old_points, widest)
        })
        .collect();
    tally.finish(50 * 40);
    let (acting, failed_old, failed_old_points) = counts.iter().fold((0, 0, 0), |a, c| (a.0 + c.0, a.1 + c.1, a.2 + c.2));
    let widest = counts.iter().map(|c| c.3).fold(0.0, f64::max);
    eprintln!("checks against the exact plan: robust term acting at {acting} of 2000 states; at V_M (1 + 1e-10) the check fails at {failed_old} over the enclosures (widest {widest:.1e}) and at {failed_old_points} at the float signals");
    assert!(acting > 500, "the robust term acted at only {acting} states");
    assert!(failed_old > 0, "the enclosures never needed more room than V_M (1 + 1e-10) leaves");
    assert_eq!(failed_old_points, 0, "at the float signals the old level should suffice");
}

/// `TrackingBounds::level_after_switch`: a jump `δ_r = δ_q̇ + K_r δ_q` of
/// the desired signals at a switch moves `V = ½ rᵀ M r` (true `M`) by no
/// more than the bound, for states with `V ≤ V_L + excess` and jumps from
/// `10⁻¹²` to `10⁻²`; aligned jumps along the strongest direction come
/// within a few per cent of it.
#[test]
fn control_level_after_switch_bounds_the_lyapunov_jump() {
    let model = builtin();
    let n = model.dof();
    let tb = TrackingBounds::certified(&model).unwrap();
    let v_l = tb.checked_level();
    let tally = Tally::new("control_level_after_switch");
    let mut r = rng(9_300);
    let mut tightest = 0.0f64;
    for s in 0..4000 {
        let truth = Model::params_from(&Float, &sample_true(&model, &mut r, s % 2 == 0));
        let q = random_q(&model, &mut r);
        let m = crba(&Float, &model, &truth, &q);
        let excess = if s % 3 == 0 { 0.0 } else { v_l * r.gen_range(0.0..1e-3) };
        let dir: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
        let v_before = (v_l + excess) * r.gen_range(0.5..1.0);
        let scale = (v_before / half_quad(&m, &dir)).sqrt();
        let r_before: Vec<f64> = dir.iter().map(|x| x * scale).collect();
        let size = 10f64.powf(r.gen_range(-12.0..-2.0));
        // Half the jumps along r itself (the worst direction for a norm).
        let (dq, dqd): (Vec<f64>, Vec<f64>) = if s % 2 == 0 {
            let u: Vec<f64> = r_before.iter().map(|x| x / scale / dir.iter().map(|d| d * d).sum::<f64>().sqrt()).collect();
            let a = r.gen_range(0.0..1.0);
            (u.iter().map(|x| a * size * x / tb.gains.k_r).collect(), u.iter().map(|x| (1.0 - a) * size * x).collect())
        } else {
            ((0..n).map(|_| size * r.gen_range(-1.0..1.0)).collect(), (0..n).map(|_| size * r.gen_range(-1.0..1.0)).collect())
        };
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let r_after: Vec<f64> = (0..n).map(|j| r_before[j] + dqd[j] + tb.gains.k_r * dq[j]).collect();
        let rise = half_quad(&m, &r_after) - v_l;
        let bound = tb.level_after_switch(excess, norm(&dq), norm(&dqd));
        assert!(tally.check(rise <= bound), "sample {s}: V − V_L = {rise:e} above the bound {bound:e}");
        if rise > 0.0 && bound > 0.0 {
            tightest = tightest.max(rise / bound);
        }
    }
    tally.finish(4000);
    eprintln!("level after a switch: V − V_L reaches {tightest:.3} of its bound");
    assert!(tightest > 0.3, "the bound was never approached ({tightest:.3})");
}
