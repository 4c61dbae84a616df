//! Plans: boundary conditions, derivatives, PZ enclosures against exact
//! values (dyadic arithmetic, `t_f` a power of two so `s = t/t_f` is exact),
//! and extrema against dense sampling and finite differences.

mod common;

use common::exact::Dy;
use common::{rng, run_cases, Tally};
use rand::Rng;
use waitr::trajectory::*;

fn random_start(r: &mut impl Rng, n: usize) -> DesiredState {
    DesiredState {
        q: (0..n).map(|_| r.gen_range(-3.0..3.0)).collect(),
        qd: (0..n).map(|_| r.gen_range(-1.2..1.2)).collect(),
        qdd: (0..n).map(|_| r.gen_range(-3.0..3.0)).collect(),
    }
}

#[test]
fn trajectory_plan_meets_boundary_conditions() {
    let mut r = rng(1);
    for _ in 0..200 {
        let settings = PlanSettings::for_joints(7);
        let start = random_start(&mut r, 7);
        let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
        let plan = Plan::new(start.clone(), k.clone(), &settings);
        let (q0, qd0, qdd0) = plan.eval(0.0);
        let (q1, qd1, qdd1) = plan.eval(settings.t_f);
        for j in 0..7 {
            assert!((q0[j] - start.q[j]).abs() < 1e-12 && (qd0[j] - start.qd[j]).abs() < 1e-12 && (qdd0[j] - start.qdd[j]).abs() < 1e-12);
            assert!((q1[j] - (start.q[j] + settings.eta[j] * k[j])).abs() < 1e-12);
            assert!(qd1[j].abs() < 1e-12 && qdd1[j].abs() < 1e-12, "plan must end at rest");
        }
        // Derivatives agree with central differences.
        let t = r.gen_range(0.01..1.99);
        let h = 1e-6;
        let (qp, qdp, _) = plan.eval(t + h);
        let (qm, qdm, _) = plan.eval(t - h);
        let (_, qd, qdd) = plan.eval(t);
        for j in 0..7 {
            assert!(((qp[j] - qm[j]) / (2.0 * h) - qd[j]).abs() < 1e-6);
            assert!(((qdp[j] - qdm[j]) / (2.0 * h) - qdd[j]).abs() < 1e-5);
        }
    }
}

/// Exact `Σ c_m s^m`, `Σ m c_m s^(m−1)`, `Σ m(m−1) c_m s^(m−2)`.
fn exact_poly(c: &[f64; 6], s: &Dy) -> [Dy; 3] {
    let mut out = [Dy::zero(), Dy::zero(), Dy::zero()];
    for m in 0..6 {
        let cm = Dy::from_f64(c[m]);
        out[0] = out[0].add(&cm.mul(&s.powi(m as u32)));
        if m >= 1 {
            out[1] = out[1].add(&cm.mul(&Dy::from_int(m as i64)).mul(&s.powi(m as u32 - 1)));
        }
        if m >= 2 {
            out[2] = out[2].add(&cm.mul(&Dy::from_int((m * (m - 1)) as i64)).mul(&s.powi(m as u32 - 2)));
        }
    }
    out
}

/// Exact `q_d`, `q̇_d`, `q̈_d` of joint `j` from the exact basis values and
/// derivatives `a, b, c` at `s` (the exact product `η_j k_j`, as the
/// enclosures have it).
#[allow(clippy::too_many_arguments)]
fn exact_joint_state(start: &DesiredState, j: usize, (eta, k): (f64, f64), (tf, inv_tf): (&Dy, &Dy), [a, da, dda]: [&Dy; 3], [b, db, ddb]: [&Dy; 3], [c, dc, ddc]: [&Dy; 3]) -> [Dy; 3] {
    let (q0, v0, a0) = (Dy::from_f64(start.q[j]), Dy::from_f64(start.qd[j]), Dy::from_f64(start.qdd[j]));
    let ek = Dy::from_f64(eta).mul(&Dy::from_f64(k));
    [
        q0.add(&v0.mul(tf).mul(a)).add(&a0.mul(tf).mul(tf).mul(b)).add(&ek.mul(c)),
        v0.mul(da).add(&a0.mul(tf).mul(db)).add(&ek.mul(dc).mul(inv_tf)),
        v0.mul(dda).mul(inv_tf).add(&a0.mul(ddb)).add(&ek.mul(ddc).mul(inv_tf).mul(inv_tf)),
    ]
}

fn inside(iv: waitr::interval::Interval, v: &Dy) -> bool {
    Dy::from_f64(iv.lo()).le(v) && v.le(&Dy::from_f64(iv.hi()))
}

#[test]
fn trajectory_enclosure_contains_exact_values() {
    let tally = Tally::new("trajectory_enclosure");
    run_cases(60, |r| {
        let n = 3;
        let mut settings = PlanSettings::for_joints(n);
        settings.t_f = [2.0, 1.0, 0.5][r.gen_range(0..3)];
        settings.n_t = [128, 16, 5][r.gen_range(0..3)];
        let start = random_start(r, n);
        let i = r.gen_range(0..settings.n_t);
        let enc = enclose_interval(&start, &settings, i);
        let inv_tf = Dy::from_f64(1.0 / settings.t_f); // exact: t_f is a power of two
        let tf = Dy::from_f64(settings.t_f);
        for _ in 0..60 {
            let u: f64 = if r.gen_bool(0.2) { [0.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(0.0..1.0) };
            let s = ((i as f64 + u) / settings.n_t as f64).clamp(i as f64 / settings.n_t as f64, (i + 1) as f64 / settings.n_t as f64);
            let sd = Dy::from_f64(s);
            let k: Vec<f64> = (0..n).map(|_| if r.gen_bool(0.2) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect();
            let [a, da, dda] = exact_poly(&A, &sd);
            let [b, db, ddb] = exact_poly(&B, &sd);
            let [c, dc, ddc] = exact_poly(&C, &sd);
            for j in 0..n {
                let [q, qd, qdd] = exact_joint_state(&start, j, (settings.eta[j], k[j]), (&tf, &inv_tf), [&a, &da, &dda], [&b, &db, &ddb], [&c, &dc, &ddc]);
                let sq = enc.q[j].slice_k(&k).map_err(|e| e.to_string())?.sliced.to_interval();
                let sqd = enc.qd[j].slice_k(&k).map_err(|e| e.to_string())?.sliced.to_interval();
                let sqdd = enc.qdd[j].slice_k(&k).map_err(|e| e.to_string())?.sliced.to_interval();
                let ok = inside(sq, &q) && inside(sqd, &qd) && inside(sqdd, &qdd);
                if !tally.check(ok) {
                    return Err(format!("escape: interval {i}, s {s}, joint {j}: {sq} {sqd} {sqdd}"));
                }
            }
        }
        Ok(())
    });
    tally.finish(10_000);
}

#[test]
fn trajectory_enclosure_is_tight_for_narrow_intervals() {
    // Over one of 128 intervals the enclosure of q should be little wider than
    // the plan's own variation there (a loose but falsifiable tightness check).
    let settings = PlanSettings::for_joints(2);
    let start = DesiredState { q: vec![0.3, -1.0], qd: vec![0.5, -0.2], qdd: vec![1.0, 0.4] };
    let enc = enclose_interval(&start, &settings, 40);
    let k = [0.3, -0.7];
    let plan = Plan::new(start, k.to_vec(), &settings);
    for j in 0..2 {
        let iv = enc.q[j].slice_k(&k).unwrap().sliced.to_interval();
        let (a, _, _) = plan.eval(enc.t.lo());
        let (b, _, _) = plan.eval(enc.t.hi());
        let variation = (a[j] - b[j]).abs();
        assert!(iv.width() < 3.0 * variation + 1e-9, "width {} vs variation {variation}", iv.width());
    }
}

#[test]
fn trajectory_extrema_match_dense_sampling_and_finite_differences() {
    let mut r = rng(9);
    let mut checked = 0;
    for _ in 0..300 {
        let n = 2;
        let settings = PlanSettings::for_joints(n);
        let start = random_start(&mut r, n);
        let k: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
        let plan = Plan::new(start.clone(), k.clone(), &settings);
        for j in 0..n {
            let (pmin, pmax) = position_extrema(&plan, j);
            let (vmin, vmax) = velocity_extrema(&plan, j);
            let (mut smin, mut smax, mut svmin, mut svmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for t in 0..=4000 {
                let (q, qd, _) = plan.eval(t as f64 / 4000.0 * settings.t_f);
                smin = smin.min(q[j]);
                smax = smax.max(q[j]);
                svmin = svmin.min(qd[j]);
                svmax = svmax.max(qd[j]);
            }
            // The true extremum is never inside the sampled range by more than rounding,
            // and sampling gets within the grid's resolution of it.
            assert!(pmax.value >= smax - 1e-12 && pmax.value - smax < 1e-6, "max {} vs sampled {smax}", pmax.value);
            assert!(pmin.value <= smin + 1e-12 && smin - pmin.value < 1e-6);
            assert!(vmax.value >= svmax - 1e-12 && vmax.value - svmax < 1e-5);
            assert!(vmin.value <= svmin + 1e-12 && svmin - vmin.value < 1e-5);
            // Gradient in k_j by finite differences of the extremum itself.
            let h = 1e-7;
            for (which, ext) in [(0, pmax), (1, pmin), (2, vmax), (3, vmin)] {
                let shifted = |d: f64| {
                    let mut kk = k.clone();
                    kk[j] += d;
                    let p = Plan::new(start.clone(), kk, &settings);
                    match which {
                        0 => position_extrema(&p, j).1.value,
                        1 => position_extrema(&p, j).0.value,
                        2 => velocity_extrema(&p, j).1.value,
                        _ => velocity_extrema(&p, j).0.value,
                    }
                };
                let fd = (shifted(h) - shifted(-h)) / (2.0 * h);
                assert!((fd - ext.dk).abs() < 1e-4 * (1.0 + fd.abs()), "gradient {which}: {} vs fd {fd}", ext.dk);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 300 * 2 * 4);
}

/// Premise (F) of `proofs/reach_wrench.md`, measured rigorously at sampled
/// times: the float `Plan::eval` the controller tracks lies within a tiny
/// distance of the exact plan, bounded by the plain interval enclosure of
/// the exact plan at that time (`enclose_plan_interval` over the interval
/// `t / t_f`, which contains the exact value). The controller's checks are
/// made over such enclosures and the jumps at switches bounded at run time
/// (`proofs/control_tracking.md`, "The float plan"); this measures how much
/// of the room they use. The bound must stay a tenth of the room
/// `TrackingBounds::switch_room` leaves for the position errors' jumps, in
/// the same relative measure for `eps_v` and the `q̈_a` box. At `t_p` the
/// next plan starts from the float value, so the gap there bounds the exact
/// chain's jump at a switch; the jump it makes in `V`, summed over switches
/// one `t_p` apart with the decay `(H6)` gives, must stay within half of the
/// room for `V`. `t_f` of 2 s (the default), 1.5 and 3 s (not powers of
/// two, so `s` is rounded). Then, for `t_f = 2` where `s` is exact, the true
/// gaps in exact dyadic arithmetic and what they would do to the decrease
/// condition if it were checked at the float plan's signals: with the
/// switch jumps, `V` must stay within a tenth of that room.
#[test]
fn trajectory_float_plan_stays_within_the_room_eps_leaves_of_the_exact_plan() {
    use waitr::interval::Interval;
    let model = waitr::model::builtin();
    let tb = waitr::control::TrackingBounds::certified(&model).unwrap();
    let (v_room, q_room) = tb.switch_room();
    let relative = q_room * tb.gains.k_r / tb.eps;
    let room = |bound: f64| relative * bound / 10.0;
    let (room_q, room_qd, room_qdd) = (room(tb.eps_p), room(tb.eps_v), room(tb.gains.k_r * tb.eps_v));
    let tally = Tally::new("float_plan_gap");
    let mut r = rng(31);
    let (mut worst, mut worst_jump) = ([0.0f64; 3], 0.0f64);
    for t_f in [2.0, 1.5, 3.0] {
        let settings = PlanSettings { t_f, ..PlanSettings::for_joints(7) };
        for _ in 0..300 {
            let plan = Plan::new(random_start(&mut r, 7), (0..7).map(|_| r.gen_range(-1.0..1.0)).collect(), &settings);
            for smp in 0..20 {
                let t = match smp {
                    0 => 0.0,
                    1 => settings.t_p,
                    2 => t_f,
                    _ => r.gen_range(0.0..t_f),
                };
                let s = (Interval::point(t) / Interval::point(t_f)).intersection(Interval::new(0.0, 1.0).unwrap()).unwrap();
                let exact = enclose_plan_interval(&plan, s);
                let (q, qd, qdd) = plan.eval(t);
                let mut jump2 = 0.0;
                for j in 0..7 {
                    let gap = [(exact.q[j] - Interval::point(q[j])).mag(), (exact.qd[j] - Interval::point(qd[j])).mag(), (exact.qdd[j] - Interval::point(qdd[j])).mag()];
                    for (w, g) in worst.iter_mut().zip(gap) {
                        *w = w.max(g);
                    }
                    tally.check(gap[0] <= room_q && gap[1] <= room_qd && gap[2] <= room_qdd);
                    jump2 += (tb.gains.k_r * gap[0] + gap[1]).powi(2);
                }
                if smp == 1 {
                    worst_jump = worst_jump.max(jump2.sqrt());
                }
            }
        }
    }
    // A jump δ of r moves V = ½ rᵀ M r by at most σ_M (ε δ + δ²/2).
    let v_jump = tb.sigma_max * (tb.eps * worst_jump + 0.5 * worst_jump * worst_jump);
    let accumulated = v_jump / (1.0 - (-tb.gains.alpha * PlanSettings::for_joints(7).t_p).exp());
    eprintln!(
        "float plan against the exact plan: at most {:.1e} rad, {:.1e} rad/s, {:.1e} rad/s² (a tenth of the room: {room_q:.1e}, {room_qd:.1e}, {room_qdd:.1e}); V moved by at most {v_jump:.1e} per switch, {accumulated:.1e} over a chain, of {v_room:.1e} allowed",
        worst[0], worst[1], worst[2]
    );
    // The true gaps, in exact dyadic arithmetic, where `s = t/t_f` is exact
    // (`t_f = 2`, the default).
    let settings = PlanSettings::for_joints(7);
    let (tf, inv_tf) = (Dy::from_f64(settings.t_f), Dy::from_f64(1.0 / settings.t_f));
    let mut true_worst = [0.0f64; 3];
    let mismatch = waitr::control::MismatchBound::new(&model);
    let nominal = model.nominal_params(&waitr::spatial::Float);
    let (mut drift, mut true_jump) = (0.0f64, 0.0f64);
    for _ in 0..300 {
        let plan = Plan::new(random_start(&mut r, 7), (0..7).map(|_| r.gen_range(-1.0..1.0)).collect(), &settings);
        for smp in 0..20 {
            let t = if smp == 0 { settings.t_p } else { r.gen_range(0.0..settings.t_f) };
            let sd = Dy::from_f64(t / settings.t_f);
            let [a, da, dda] = exact_poly(&A, &sd);
            let [b, db, ddb] = exact_poly(&B, &sd);
            let [c, dc, ddc] = exact_poly(&C, &sd);
            let (q, qd, qdd) = plan.eval(t);
            let mut gaps = [[0.0f64; 3]; 7];
            for j in 0..7 {
                let [eq, eqd, eqdd] = exact_joint_state(&plan.start, j, (plan.eta[j], plan.k[j]), (&tf, &inv_tf), [&a, &da, &dda], [&b, &db, &ddb], [&c, &dc, &ddc]);
                for (m, (fl, ex)) in [(q[j], eq), (qd[j], eqd), (qdd[j], eqdd)].into_iter().enumerate() {
                    gaps[j][m] = Dy::from_f64(fl).sub(&ex).abs().approx();
                    true_worst[m] = true_worst[m].max(gaps[j][m]);
                }
            }
            // What the gap does to (D), which the controller checks at the
            // float plan's signals (proofs/control_tracking.md, "The float
            // plan"): r moves by δ_r, q̇_a and q̈_a by δ_1, δ_2, and with
            // ‖r‖ ≤ ε the decrease condition of the exact chain loses at
            // most ‖δ_r‖ (ρ̄ + ‖v‖ + α σ_M ε) + ε (σ_M ‖δ_2‖ + ‖C‖ ‖δ_1‖).
            let norm = |f: &dyn Fn(&[f64; 3]) -> f64| gaps.iter().map(|g| f(g).powi(2)).sum::<f64>().sqrt();
            let k_r = tb.gains.k_r;
            let (d_r, d_1, d_2) = (norm(&|g| k_r * g[0] + g[1]), norm(&|g| g[1] + k_r * g[0]), norm(&|g| g[2] + k_r * g[1]));
            let pt = |v: &[f64]| v.iter().map(|&x| Interval::point(x)).collect::<Vec<_>>();
            let rho = mismatch.rho(&pt(&q), &pt(&qd), &pt(&qd), &pt(&qdd));
            let rho_norm = rho.iter().map(|x| x * x).sum::<f64>().sqrt();
            let c = common::c_norm(&model, &nominal, &q, &qd);
            let loss = d_r * (rho_norm + tb.robust_input_bound(rho_norm) + tb.gains.alpha * tb.sigma_max * tb.eps) + tb.eps * (tb.sigma_max * d_2 + c * d_1);
            drift = drift.max(loss);
            if smp == 0 {
                true_jump = true_jump.max(tb.sigma_max * (tb.eps * d_r + 0.5 * d_r * d_r));
            }
        }
    }
    // V ≤ V_L + drift/α between switches, plus the decaying jumps.
    let true_total = drift / tb.gains.alpha + true_jump / (1.0 - (-tb.gains.alpha * settings.t_p).exp());
    eprintln!(
        "true gaps (t_f = 2, exact arithmetic): {:.1e} rad, {:.1e} rad/s, {:.1e} rad/s²; (D) loses at most {drift:.1e}, a switch moves V by {true_jump:.1e}: V stays within {true_total:.1e} of the checked level, of {v_room:.1e} allowed",
        true_worst[0], true_worst[1], true_worst[2]
    );
    assert!(true_total <= 0.1 * v_room, "the float plan could take V {true_total:.1e} above the checked level, more than a tenth of {v_room:.1e}");
    tally.finish(3 * 300 * 20 * 7);
    assert!(accumulated <= 0.5 * v_room, "the switch jumps could take V {accumulated:.1e} above the checked level, more than half of {v_room:.1e}");
}

/// A start state so large that the enclosure's coefficients overflow gives
/// the whole line (an infinite remainder), not a panic.
#[test]
fn trajectory_enclosure_of_an_overflowing_start_is_the_whole_line() {
    let settings = PlanSettings::for_joints(2);
    let start = DesiredState { q: vec![0.0, 0.1], qd: vec![1e308, 0.2], qdd: vec![0.3, -1e308] };
    let enc = enclose_interval(&start, &settings, 5);
    for j in 0..2 {
        assert_eq!(enc.q[j].remainder()[0], f64::INFINITY, "q of joint {j}");
    }
    // The velocity multiplies 1e308 by coefficients below 1 only: finite.
    assert!(enc.qd[0].remainder()[0].is_finite(), "qd of joint 0");
}
