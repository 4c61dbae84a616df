//! Soundness of the reachable contact-wrench sets and the contact
//! constraints: sampled plans, times, true parameters and tracking errors
//! (inside their bounds), and closed-loop rollouts of the controller on the
//! true system; the numeric wrench must lie in the enclosure sliced at `k`
//! and every constraint value below its bound.

mod common;

use common::{ball, c_norm, coordinate_descent, rng, sample_true, Tally};
use rand::Rng;
use waitr::constraints::ContactConstraint;
use waitr::control::{Gains, RobustController, TrackingBounds};
use waitr::dynamics::{eigen_bounds_cached, forward_dynamics, object_wrench, EigenBoundOptions, RneaInput};
use waitr::interval::Interval;
use waitr::model::{builtin, BodyParams, Model};
use waitr::sim::StepRecord;
use waitr::reach::{reach_iteration, ReachSet, ReachSettings};
use waitr::spatial::Float;
use waitr::trajectory::{DesiredState, Plan};

fn bounds(model: &Model) -> TrackingBounds {
    let (b, _) = eigen_bounds_cached(model, None, &EigenBoundOptions::default()).unwrap();
    TrackingBounds::new(Gains::default(), b.sigma_m, b.sigma_max).unwrap()
}


fn start_state(r: &mut impl Rng) -> DesiredState {
    DesiredState {
        q: vec![r.gen_range(-1.0..1.0), r.gen_range(-1.2..0.2), r.gen_range(-1.0..1.0), r.gen_range(-2.2..-1.0), r.gen_range(-1.0..1.0), r.gen_range(-0.5..1.5), r.gen_range(-1.0..1.0)],
        qd: (0..7).map(|_| r.gen_range(-0.3..0.3)).collect(),
        qdd: (0..7).map(|_| r.gen_range(-0.5..0.5)).collect(),
    }
}

/// A configuration with the tray close to level (the static wrench nearly
/// normal), found by random search and coordinate descent, so that plans can
/// approach the slip boundary from the feasible side.
fn level_start(model: &Model, r: &mut impl Rng) -> DesiredState {
    let p = model.nominal_params(&Float);
    let z = vec![0.0; 7];
    let tilt = |q: &[f64]| {
        let (f, _) = object_wrench(&Float, model, &p, &RneaInput { q, qd: &z, qd_aux: None, qdd: &z, gravity: true });
        (f[0] * f[0] + f[1] * f[1]).sqrt() / f[2].max(1e-9)
    };
    let mut best = start_state(r).q;
    let mut bv = tilt(&best);
    for _ in 0..300 {
        let q = start_state(r).q;
        let v = tilt(&q);
        if v < bv {
            bv = v;
            best = q;
        }
    }
    let (best, _) = coordinate_descent(best, bv, 0.2, 1e-5, 0..7, |_, x| x, tilt);
    DesiredState::at_rest(best)
}

fn settings(model: &Model, n_t: usize) -> ReachSettings {
    let mut s = ReachSettings::for_model(model);
    s.plan.n_t = n_t;
    s.input = false;
    s
}

fn contact_constraints(model: &Model, reach: &ReachSet) -> Vec<ContactConstraint> {
    reach.intervals.iter().map(|i| ContactConstraint::new(i, model.dof(), model.contact.mu_s.lo(), model.contact.patch_radius.lo(), 0.01)).collect()
}

/// The three contact functions of a wrench (MATH §5), in the contact frame.
fn h(f: &[f64; 3], n: &[f64; 3], mu: f64, radius: f64) -> [f64; 3] {
    [-f[2], f[0] * f[0] + f[1] * f[1] - mu * mu * f[2] * f[2], n[1] * n[1] + n[0] * n[0] - radius * radius * f[2] * f[2]]
}

/// Is the wrench in the enclosure of interval `i` sliced at `k`, and are the
/// constraint bounds above its contact functions?
fn check_wrench(reach: &ReachSet, cons: &[ContactConstraint], i: usize, k: &[f64], f: &[f64; 3], n: &[f64; 3], mu: f64, radius: f64) -> Result<(), String> {
    let iv = &reach.intervals[i];
    let fs = iv.wrench().force.slice_k(k).unwrap().sliced.interval();
    let ns = iv.wrench().moment.slice_k(k).unwrap().sliced.interval();
    for c in 0..3 {
        if !fs[c].contains(f[c]) || !ns[c].contains(n[c]) {
            return Err(format!("interval {i}: wrench ({f:?}, {n:?}) outside ({fs:?}, {ns:?})"));
        }
    }
    let hv = h(f, n, mu, radius);
    let fast = cons[i].eval(k, None);
    let sound = cons[i].sound_upper(k);
    let margin = cons[i].margin;
    if hv[0] + margin > fast.sep + 1e-9 || hv[1] > fast.slip + 1e-9 || hv[2] > fast.tip + 1e-9 {
        return Err(format!("interval {i}: h = {hv:?} above the constraint values {fast:?}"));
    }
    if hv[0] + margin > sound.sep || hv[1] > sound.slip || hv[2] > sound.tip {
        return Err(format!("interval {i}: h = {hv:?} above the sound bounds {sound:?}"));
    }
    Ok(())
}

/// One closed-loop step against the sets of the plan it tracks: the state
/// stays in interval `i`'s bound box for `‖C‖` (at the true parameters) and
/// `ρ`, the premises of the acceleration bound, and the executed wrench
/// passes [`check_wrench`] at the plan's `k`.
#[allow(clippy::too_many_arguments)]
fn check_step(model: &Model, tp: &[BodyParams<Float>], reach: &ReachSet, cons: &[ContactConstraint], i: usize, k: &[f64], st: &StepRecord, mu: f64, radius: f64) -> Result<(), String> {
    let cn = c_norm(model, tp, &st.q, &st.qd);
    if !(cn <= reach.intervals[i].c_norm && st.rho_norm <= reach.intervals[i].rho_norm) {
        return Err(format!("t = {}: the state left interval {i}'s bound box", st.t));
    }
    let (f, n) = object_wrench(&Float, model, tp, &RneaInput { q: &st.q, qd: &st.qd, qd_aux: None, qdd: &st.qdd, gravity: true });
    check_wrench(reach, cons, i, k, &f, &n, mu, radius)
}

/// Sampled executed wrenches against the sliced enclosures, for `starts`
/// start states with the wrench computed per group of `split` intervals.
/// A quarter of the times are interval ends, where the time restriction of
/// a group's wrench to its members meets.
fn wrench_suite(tally: &Tally, seed: u64, starts: usize, n_t: usize, split: usize) {
    let model = builtin();
    let tb = bounds(&model);
    let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    let mut r = rng(seed);
    for _ in 0..starts {
        let start = start_state(&mut r);
        let s = ReachSettings { wrench_split: split, ..settings(&model, n_t) };
        let reach = reach_iteration(&model, &start, &s, &tb).unwrap();
        let cons = contact_constraints(&model, &reach);
        for smp in 0..2600 {
            let vertex = smp % 4 == 0;
            let k: Vec<f64> = (0..7).map(|_| if vertex { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect();
            let plan = Plan::new(start.clone(), k.clone(), &s.plan);
            let i = r.gen_range(0..s.plan.n_t);
            let ti = reach.intervals[i].t;
            let t = match smp % 8 {
                1 => ti.lo(),
                5 => ti.hi(),
                _ => (ti.lo() + r.gen_range(0.0..=1.0) * (ti.hi() - ti.lo())).clamp(ti.lo(), ti.hi()),
            };
            let (qd_, qdd_, qddd_) = plan.eval(t);
            // Tracking errors are bounded in the 2-norm (a ball per group).
            let e = ball(&mut r, 7, tb.eps_p, vertex);
            let ed = ball(&mut r, 7, tb.eps_v, vertex);
            let da = ball(&mut r, 7, reach.intervals[i].accel_dev, vertex);
            let q: Vec<f64> = (0..7).map(|j| qd_[j] - e[j]).collect();
            let qv: Vec<f64> = (0..7).map(|j| qdd_[j] - ed[j]).collect();
            let qa: Vec<f64> = (0..7).map(|j| qddd_[j] + da[j]).collect();
            let p = Model::params_from(&Float, &sample_true(&model, &mut r, vertex));
            let (f, n) = object_wrench(&Float, &model, &p, &RneaInput { q: &q, qd: &qv, qd_aux: None, qdd: &qa, gravity: true });
            let res = check_wrench(&reach, &cons, i, &k, &f, &n, mu, radius);
            assert!(tally.check(res.is_ok()), "split {split}, n_t {n_t}: {}", res.unwrap_err());
        }
    }
}

#[test]
fn reach_wrench_contains_sampled_wrenches() {
    // The default grouping (2 intervals per wrench computation).
    let tally = Tally::new("reach_wrench");
    wrench_suite(&tally, 31, 4, 32, ReachSettings::for_model(&builtin()).wrench_split);
    tally.finish(10_000);
}

#[test]
fn reach_wrench_contains_sampled_wrenches_for_other_groupings() {
    // One interval per computation, and groups of 3 over 31 intervals (the
    // last group has one interval; members' time ranges are not dyadic).
    let tally = Tally::new("reach_wrench_groupings");
    wrench_suite(&tally, 32, 2, 31, 1);
    wrench_suite(&tally, 33, 2, 31, 3);
    // The planner's coarse first pass (`PlannerSettings::coarse_wrench_split`).
    wrench_suite(&tally, 34, 1, 32, 16);
    tally.finish(10_000);
}

#[test]
fn reach_closed_loop_wrench_stays_in_enclosure_near_the_boundary() {
    // Whole rollouts of the controller on the true system, of plans scaled
    // to come closest to the slip boundary at their k (0 or random).
    use rayon::prelude::*;
    let model = builtin();
    let tb = bounds(&model);
    let ctrl = RobustController::new(&model, tb);
    let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    let rollouts = 8;
    let results: Vec<(usize, f64, f64)> = (0..rollouts)
        .into_par_iter()
        .map(|ro| {
            let mut r = rng(500 + ro as u64);
            // From a level tray, scale an initial acceleration (and velocity)
            // of the plan by bisection until the worst slip bound over the
            // plan at k = 0 is just below zero: a plan on the slip boundary.
            let level = level_start(&model, &mut r);
            let dir_a: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
            let dir_v: Vec<f64> = (0..7).map(|_| r.gen_range(-0.3..0.3)).collect();
            // Half of the plans at k = 0, half at a random k, so the sets'
            // dependence on k is checked near the boundary too.
            let k: Vec<f64> = (0..7).map(|_| if ro % 2 == 0 { 0.0 } else { r.gen_range(-1.0..1.0) }).collect();
            let s = settings(&model, 32);
            let state = |alpha: f64| DesiredState { q: level.q.clone(), qd: dir_v.iter().map(|x| x * alpha).collect(), qdd: dir_a.iter().map(|x| x * alpha).collect() };
            let worst_at = |alpha: f64| -> (f64, ReachSet, Vec<ContactConstraint>) {
                let reach = reach_iteration(&model, &state(alpha), &s, &tb).unwrap();
                let cons = contact_constraints(&model, &reach);
                let w = cons.iter().map(|c| c.sound_upper(&k).slip).fold(f64::MIN, f64::max);
                (w, reach, cons)
            };
            let (mut lo, mut hi) = (0.0, 6.0);
            let (mut best, mut reach, mut cons) = worst_at(lo);
            for _ in 0..14 {
                let m = 0.5 * (lo + hi);
                let (w, rs, cs) = worst_at(m);
                if w <= 0.0 {
                    lo = m;
                    best = w;
                    reach = rs;
                    cons = cs;
                } else {
                    hi = m;
                }
            }
            let start = state(lo);
            let best_k = k.clone();
            let plan = Plan::new(start.clone(), best_k.clone(), &s.plan);
            let tp = Model::params_from(&Float, &sample_true(&model, &mut r, ro % 2 == 0));
            let mut steps = 0;
            let mut worst_ratio = 0.0f64;
            waitr::sim::simulate_chain(&ctrl, &tp, std::slice::from_ref(&plan), s.plan.t_p, 2e-3, |st| {
                if st.t >= s.plan.t_f {
                    return;
                }
                let i = ((st.t / s.plan.t_f * s.plan.n_t as f64) as usize).min(s.plan.n_t - 1);
                for j in 0..7 {
                    worst_ratio = worst_ratio.max((st.qdd[j] - st.qdd_des[j]).abs() / reach.intervals[i].accel_dev);
                }
                check_step(&model, &tp, &reach, &cons, i, &best_k, st, mu, radius).unwrap();
                steps += 1;
            })
            .unwrap();
            let _ = forward_dynamics;
            (steps, best, worst_ratio)
        })
        .collect();
    let steps: usize = results.iter().map(|r| r.0).sum();
    let slips: Vec<f64> = results.iter().map(|r| r.1).collect();
    eprintln!("reach closed loop: {rollouts} rollouts, {steps} steps checked; worst slip bound per plan {slips:?}; worst |q̈ − q̈_d|/a_i = {:.3}", results.iter().map(|r| r.2).fold(0.0, f64::max));
    assert!(slips.iter().filter(|&&w| w <= 0.0 && w > -1e-3).count() >= rollouts / 2, "too few plans near the slip boundary: {slips:?}");
    assert!(steps >= rollouts * 900, "checked only {steps} steps");
}

/// Plan switches, as the receding-horizon loop makes them: rollouts of four
/// plans, each starting from the previous plan's desired state at `t_p`
/// with its own random `k`, tracked as one chain on the true system, so the
/// tracking error is carried across every switch. At every step the
/// executed wrench lies in the sets of the plan being tracked, sliced at
/// that plan's `k`, and below its constraint bounds, and the state stays in
/// the interval's bound box for `‖C‖` and `ρ`.
#[test]
fn reach_closed_loop_wrench_stays_in_enclosure_across_plan_switches() {
    use rayon::prelude::*;
    let model = builtin();
    let tb = bounds(&model);
    let ctrl = RobustController::new(&model, tb);
    let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    let s = settings(&model, 32);
    let (t_p, t_f, n_t) = (s.plan.t_p, s.plan.t_f, s.plan.n_t);
    let (rollouts, plans_per_rollout) = (8usize, 4usize);
    let results: Vec<(usize, usize)> = (0..rollouts)
        .into_par_iter()
        .map(|ro| {
            let mut r = rng(700 + ro as u64);
            // A level tray, already moving: later plans start from moving states.
            let mut start = level_start(&model, &mut r);
            start.qd = (0..7).map(|_| r.gen_range(-0.3..0.3)).collect();
            start.qdd = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
            let mut plans = Vec::new();
            let mut sets = Vec::new();
            for _ in 0..plans_per_rollout {
                let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
                let reach = reach_iteration(&model, &start, &s, &tb).unwrap();
                let cons = contact_constraints(&model, &reach);
                let plan = Plan::new(start.clone(), k, &s.plan);
                let (q, qd, qdd) = plan.eval(t_p);
                start = DesiredState { q, qd, qdd };
                plans.push(plan);
                sets.push((reach, cons));
            }
            let tp = Model::params_from(&Float, &sample_true(&model, &mut r, ro % 2 == 0));
            let (mut steps, mut after_switch) = (0usize, 0usize);
            waitr::sim::simulate_chain(&ctrl, &tp, &plans, t_p, 2e-3, |st| {
                // The plan the chain tracks at this time (as `chain_desired`).
                let p = ((st.t / t_p).floor() as usize).min(plans.len() - 1);
                let local = st.t - p as f64 * t_p;
                if local >= t_f {
                    return;
                }
                let i = ((local / t_f * n_t as f64) as usize).min(n_t - 1);
                let (reach, cons) = &sets[p];
                check_step(&model, &tp, reach, cons, i, &plans[p].k, st, mu, radius).unwrap_or_else(|e| panic!("rollout {ro}, plan {p}: {e}"));
                steps += 1;
                after_switch += (p > 0) as usize;
            })
            .unwrap();
            (steps, after_switch)
        })
        .collect();
    let (steps, after_switch): (usize, usize) = results.iter().fold((0, 0), |a, r| (a.0 + r.0, a.1 + r.1));
    eprintln!("reach closed loop across plan switches: {rollouts} rollouts of {plans_per_rollout} plans, {steps} steps checked, {after_switch} after a switch");
    // 3 t_p + t_f = 5 s per rollout at 2 ms steps.
    assert!(steps >= rollouts * 2400 && after_switch >= rollouts * 1900, "checked only {steps} steps, {after_switch} after a switch");
}

#[test]
fn reach_contact_gradients_match_finite_differences() {
    let model = builtin();
    let tb = bounds(&model);
    let mut r = rng(41);
    let start = start_state(&mut r);
    let s = settings(&model, 8);
    let reach = reach_iteration(&model, &start, &s, &tb).unwrap();
    let cons = contact_constraints(&model, &reach);
    let mut checked = 0;
    for c in &cons {
        for _ in 0..10 {
            let k: Vec<f64> = (0..7).map(|_| r.gen_range(-0.95..0.95)).collect();
            let mut g = [vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]];
            c.eval(&k, Some(&mut g));
            for j in 0..7 {
                let h = 1e-6;
                let (mut kp, mut km) = (k.clone(), k.clone());
                kp[j] += h;
                km[j] -= h;
                let (vp, vm) = (c.eval(&kp, None), c.eval(&km, None));
                let fd = [(vp.sep - vm.sep) / (2.0 * h), (vp.slip - vm.slip) / (2.0 * h), (vp.tip - vm.tip) / (2.0 * h)];
                for q in 0..3 {
                    assert!((fd[q] - g[q][j]).abs() < 1e-5 * (1.0 + fd[q].abs()), "constraint {q}, k_{j}: {} vs fd {}", g[q][j], fd[q]);
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 8 * 10 * 7 * 3);
}

#[test]
fn reach_without_uncertainty_or_tracking_is_tight_on_the_nominal_plan() {
    // --uncertainty 0 --tracking off: the enclosure of the nominal model's
    // wrench along the nominal plan; it must contain it and be narrow.
    let mut model = builtin();
    for j in &mut model.joints {
        j.uncertainty.mass = Interval::point(j.inertial.mass);
        j.uncertainty.inertia = waitr::interval::IMat3::from_f64(j.inertial.inertia);
    }
    let o = model.object.as_mut().unwrap();
    o.uncertainty.mass = Interval::point(o.inertial.mass);
    o.uncertainty.inertia = waitr::interval::IMat3::from_f64(o.inertial.inertia);
    let tb = bounds(&builtin());
    let mut s = settings(&model, 128);
    s.tracking = false;
    let start = DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.0; 7], qdd: vec![0.0; 7] };
    let reach = reach_iteration(&model, &start, &s, &tb).unwrap();
    let k = [0.5, -0.3, 0.2, 0.8, -0.6, 0.1, -0.9];
    let plan = Plan::new(start, k.to_vec(), &s.plan);
    let p = model.nominal_params(&Float);
    let mut worst_width: f64 = 0.0;
    for iv in &reach.intervals {
        let fs = iv.wrench().force.slice_k(&k).unwrap().sliced.interval();
        for t in [iv.t.lo(), iv.t.mid(), iv.t.hi()] {
            let t = t.clamp(0.0, s.plan.t_f);
            let (q, qd, qdd) = plan.eval(t);
            let (f, _) = object_wrench(&Float, &model, &p, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true });
            for c in 0..3 {
                assert!(fs[c].contains(f[c]), "nominal wrench outside at t = {t}");
            }
        }
        worst_width = worst_width.max(fs.iter().map(|x| x.width()).fold(0.0, f64::max));
    }
    eprintln!("nominal enclosure: widest force component {worst_width:e} N over one interval");
    assert!(worst_width < 0.05, "the exact-model enclosure is too loose: {worst_width}");
}

#[test]
fn reach_tightness_ratio_is_finite_and_reported() {
    // Enclosure width (sliced at k) over the sampled range, per wrench
    // component, averaged over intervals. WAITR_WRITE_REPORTS=1 writes
    // reports/soundness/reach_tightness.md.
    let model = builtin();
    let tb = bounds(&model);
    let mut r = rng(77);
    let start = DesiredState { q: vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0], qd: vec![0.2; 7], qdd: vec![0.3; 7] };
    let s = settings(&model, 16);
    let reach = reach_iteration(&model, &start, &s, &tb).unwrap();
    let names = ["f_x", "f_y", "f_z", "n_x", "n_y", "n_z"];
    let mut ratios = vec![Vec::new(); 6];
    let mut samples = 0;
    for _ in 0..3 {
        let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
        let plan = Plan::new(start.clone(), k.clone(), &s.plan);
        for iv in &reach.intervals {
            let fs = iv.wrench().force.slice_k(&k).unwrap().sliced.interval();
            let ns = iv.wrench().moment.slice_k(&k).unwrap().sliced.interval();
            let (mut lo, mut hi) = ([f64::MAX; 6], [f64::MIN; 6]);
            for smp in 0..200 {
                let t = (iv.t.lo() + r.gen_range(0.0..=1.0) * (iv.t.hi() - iv.t.lo())).clamp(0.0, s.plan.t_f);
                let (qd_, qdd_, qddd_) = plan.eval(t);
                let surface = smp % 2 == 0;
                let e = ball(&mut r, 7, tb.eps_p, surface);
                let ed = ball(&mut r, 7, tb.eps_v, surface);
                let da = ball(&mut r, 7, iv.accel_dev, surface);
                let q: Vec<f64> = (0..7).map(|j| qd_[j] - e[j]).collect();
                let qv: Vec<f64> = (0..7).map(|j| qdd_[j] - ed[j]).collect();
                let qa: Vec<f64> = (0..7).map(|j| qddd_[j] + da[j]).collect();
                let p = Model::params_from(&Float, &sample_true(&model, &mut r, smp % 4 == 0));
                let (f, n) = object_wrench(&Float, &model, &p, &RneaInput { q: &q, qd: &qv, qd_aux: None, qdd: &qa, gravity: true });
                for c in 0..3 {
                    assert!(fs[c].contains(f[c]) && ns[c].contains(n[c]));
                    lo[c] = lo[c].min(f[c]);
                    hi[c] = hi[c].max(f[c]);
                    lo[c + 3] = lo[c + 3].min(n[c]);
                    hi[c + 3] = hi[c + 3].max(n[c]);
                }
                samples += 1;
            }
            for c in 0..6 {
                let w = if c < 3 { fs[c].width() } else { ns[c - 3].width() };
                ratios[c].push(w / (hi[c] - lo[c]).max(1e-12));
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut md = String::from("# Tightness of the contact-wrench enclosures\n\nGenerated by `tests/reach.rs::reach_tightness_ratio_is_finite_and_reported` (`WAITR_WRITE_REPORTS=1 cargo test --release --test reach tightness`). Built-in model, start q = (0, −0.5, 0, −1.5, 0, 0.5, 0), q̇0 = 0.2, q̈0 = 0.3 per joint, 16 intervals, 3 random plans k, 200 samples per interval (time, true parameters at vertices and inside the ±3 % box, tracking errors on and inside their 2-norm balls). Ratio = width of the enclosure sliced at k over the range the samples span (1 = tight; sampling under-explores the true range, so the ratio over-states the looseness).\n\n| component | mean ratio | max ratio |\n|---|---|---|\n");
    for c in 0..6 {
        let mx = ratios[c].iter().cloned().fold(0.0, f64::max);
        md.push_str(&format!("| {} | {:.2} | {:.2} |\n", names[c], mean(&ratios[c]), mx));
        assert!(mean(&ratios[c]).is_finite() && mean(&ratios[c]) >= 1.0, "ratio below 1 means a sample escaped: {}", names[c]);
    }
    md.push_str(&format!("\n{samples} samples, all inside their enclosures.\n"));
    eprintln!("{md}");
    if std::env::var("WAITR_WRITE_REPORTS").is_ok() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/reports/soundness");
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(format!("{dir}/reach_tightness.md"), md).unwrap();
    }
}

#[test]
fn reach_joint_states_and_inputs_of_rollouts_stay_in_their_limit_components() {
    // Closed-loop rollouts: the executed q, q̇ and the applied input u lie in
    // the P(k) ± R (+ input radius) ranges the limit constraints are built on.
    use waitr::constraints::{limit_constraints, LimitKind};
    let model = builtin();
    let tb = bounds(&model);
    let ctrl = RobustController::new(&model, tb);
    let mut checked = 0usize;
    let mut r = rng(909);
    for ro in 0..6 {
        let start = start_state(&mut r);
        let mut s = settings(&model, 16);
        s.input = true;
        // Both input enclosures: the PZ-RNEA (per interval, per group of 4,
        // per uneven groups of 3) and the interval RNEA over the box (alone,
        // and with every interval falling back to the grouped PZ-RNEA).
        s.input_by_intervals = ro >= 3;
        s.input_split = [1, 4, 3, 4, 4, 4][ro];
        if ro == 5 {
            s.input_pz_above = 0.0;
        }
        let reach = reach_iteration(&model, &start, &s, &tb).unwrap();
        // The PZ-RNEA's inputs depend on k; the interval RNEA's are constants.
        let pz_inputs = reach.intervals.iter().filter(|iv| iv.input.as_ref().unwrap().iter().all(|p| !p.is_empty())).count();
        if ro < 3 || ro == 5 {
            assert_eq!(pz_inputs, s.plan.n_t, "rollout {ro}");
        }
        let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
        let plan = Plan::new(start.clone(), k.clone(), &s.plan);
        let limits: Vec<_> = reach.intervals.iter().map(|iv| limit_constraints(&model, iv)).collect();
        let tp = Model::params_from(&Float, &sample_true(&model, &mut r, ro % 2 == 0));
        waitr::sim::simulate_chain(&ctrl, &tp, std::slice::from_ref(&plan), s.plan.t_p, 2e-3, |st| {
            if st.t >= s.plan.t_f {
                return;
            }
            let i = ((st.t / s.plan.t_f * s.plan.n_t as f64) as usize).min(s.plan.n_t - 1);
            for c in &limits[i] {
                let p = c.comp.poly.eval(&k);
                let rad = c.comp.radius;
                let (value, extra) = match c.kind {
                    LimitKind::PositionUpper | LimitKind::PositionLower => (st.q[c.joint], 0.0),
                    LimitKind::Velocity => (st.qd[c.joint], 0.0),
                    LimitKind::Torque => (st.u[c.joint], reach.intervals[i].input_radius),
                };
                // Strict check: P(k) enclosed in interval arithmetic.
                let pi = c.comp.poly.eval_interval(&k);
                let lo = (pi - waitr::interval::Interval::point(rad + extra)).lo();
                let hi = (pi + waitr::interval::Interval::point(rad + extra)).hi();
                assert!(lo <= value && value <= hi, "{:?} of joint {} at t = {}: {value} outside {p} ± {}", c.kind, c.joint, st.t, rad + extra);
                // The constraint value bounds the limit function itself.
                let mut g = vec![0.0; 7];
                let v = c.eval(&k, &mut g);
                let joint = &model.joints[c.joint];
                let truth = match c.kind {
                    LimitKind::PositionUpper => value - joint.position_limit.unwrap().1,
                    LimitKind::PositionLower => joint.position_limit.unwrap().0 - value,
                    LimitKind::Velocity => value.abs() - joint.velocity_limit,
                    LimitKind::Torque => value.abs() - joint.torque_limit,
                };
                assert!(truth <= c.sound_upper(&k), "{:?}: limit function {truth} above its bound {v}", c.kind);
                checked += 1;
            }
        })
        .unwrap();
    }
    eprintln!("limit components: {checked} checks on 6 rollouts");
    assert!(checked > 5 * 900 * 7 * 2, "checked only {checked}");
}

#[test]
fn reach_coarse_first_keeps_the_coarse_wrench_only_where_settled() {
    // Intervals whose fine group has an unsettled member, or that the coarse
    // pass did not reach, carry the fine computation's sets float for float;
    // the others carry the coarse computation's wrench, which the predicate
    // accepted. The pass stops after the first coarse group in which no fine
    // group is wholly settled, and asks the predicate of no interval after
    // it. Every set but the wrench (and its acceleration bound) is the fine
    // computation's.
    use std::sync::atomic::{AtomicUsize, Ordering};
    use waitr::reach::{reach_iteration_among, reach_iteration_coarse_first, CoarseFirst, IntervalReach};
    let model = builtin();
    let tb = bounds(&model);
    let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    let mut r = rng(41);
    let obstacles = vec![waitr::constraints::BoxObstacle::axis_aligned([0.45, 0.1, 0.5], [0.05, 0.05, 0.05])];
    let (mut kept_total, mut redone_total, mut unreached_total) = (0, 0, 0);
    for round in 0..4 {
        // A level tray at rest, where the early intervals settle, and moving starts.
        let start = if round == 0 { level_start(&model, &mut r) } else { start_state(&mut r) };
        let mut s = ReachSettings::for_model(&model);
        s.plan.n_t = 64;
        // The planner's test; a pattern that splits groups but saves a fine
        // group in each of the first three coarse groups; and one whose
        // third coarse group saves none, so the pass ends there although
        // the fourth would settle two fine groups.
        let never_active = |iv: &IntervalReach| {
            let v = ContactConstraint::new(iv, 7, mu, radius, 0.01).upper_over_all_k();
            v.sep < -1e-3 && v.slip < -1e-3 && v.tip < -1e-3
        };
        let pattern = |iv: &IntervalReach| iv.index % 5 != 3;
        let prefix_and_end = |iv: &IntervalReach| iv.index < 20 || iv.index >= 56;
        let settled: &(dyn Fn(&IntervalReach) -> bool + Sync) = match round {
            2 => &pattern,
            3 => &prefix_and_end,
            _ => &never_active,
        };
        let asked = AtomicUsize::new(0);
        let counted = |iv: &IntervalReach| {
            asked.fetch_add(1, Ordering::Relaxed);
            settled(iv)
        };
        let (got, kept) = reach_iteration_coarse_first(&model, &start, &s, &tb, &obstacles, &CoarseFirst { split: 16, settled: &counted }).unwrap();
        let fine = reach_iteration_among(&model, &start, &s, &tb, &obstacles).unwrap();
        let coarse = reach_iteration_among(&model, &start, &ReachSettings { wrench_split: 16, ..s.clone() }, &tb, &obstacles).unwrap();
        let m = s.wrench_split;
        assert_eq!(m, 4, "the test's fine groups nest in its coarse groups");
        let fine_group = |i: usize| i - i % m..(i - i % m + m).min(64);
        // The coarse groups the pass reaches: up to the first that saves no fine group.
        let accepted: Vec<bool> = coarse.intervals.iter().map(settled).collect();
        let saves_one = |g: usize| (g * 16..(g + 1) * 16).step_by(m).any(|f| fine_group(f).all(|j| accepted[j]));
        let reached = (0..4).position(|g| !saves_one(g)).map_or(4, |g| g + 1);
        if round == 3 {
            assert_eq!(reached, 3, "the prefix pattern must stop the pass at its third group");
        }
        assert_eq!(asked.load(Ordering::Relaxed), 16 * reached, "round {round}: the predicate was asked outside the coarse groups reached");
        let kept_before = kept_total;
        let wrench_of = |x: &IntervalReach| format!("{:?}", (&x.wrench().force, &x.wrench().moment, x.accel_dev));
        let rest_of = |x: &IntervalReach| format!("{:?}", (&x.occupancy, &x.input, x.input_radius, x.rho_norm, x.c_norm, &x.q, &x.qd, x.t, x.index));
        for i in 0..64 {
            let (g, f, c) = (&got.intervals[i], &fine.intervals[i], &coarse.intervals[i]);
            assert_eq!(rest_of(g), rest_of(f), "round {round}, interval {i}");
            let in_reach = i / 16 < reached;
            assert_eq!(kept[i], in_reach && fine_group(i).all(|j| accepted[j]), "round {round}, interval {i}");
            if kept[i] {
                assert_eq!(wrench_of(g), wrench_of(c), "round {round}, interval {i}");
                kept_total += 1;
            } else {
                assert_eq!(wrench_of(g), wrench_of(f), "round {round}, interval {i}");
                redone_total += 1;
                unreached_total += usize::from(!in_reach && fine_group(i).all(|j| accepted[j]));
            }
        }
        eprintln!("round {round}: {} of 64 intervals kept the coarse wrench; the pass reached {reached} of 4 coarse groups", kept_total - kept_before);
    }
    eprintln!("coarse first: {kept_total} intervals kept the coarse wrench, {redone_total} were redone, {unreached_total} of them settled but beyond the pass");
    assert!(kept_total > 20 && redone_total > 20 && unreached_total >= 8, "{kept_total} kept, {redone_total} redone, {unreached_total} beyond the pass");
}
