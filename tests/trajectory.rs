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
                let (q0, v0, a0) = (Dy::from_f64(start.q[j]), Dy::from_f64(start.qd[j]), Dy::from_f64(start.qdd[j]));
                let ek = Dy::from_f64(settings.eta[j]).mul(&Dy::from_f64(k[j]));
                let q = q0.add(&v0.mul(&tf).mul(&a)).add(&a0.mul(&tf).mul(&tf).mul(&b)).add(&ek.mul(&c));
                let qd = v0.mul(&da).add(&a0.mul(&tf).mul(&db)).add(&ek.mul(&dc).mul(&inv_tf));
                let qdd = v0.mul(&dda).mul(&inv_tf).add(&a0.mul(&ddb)).add(&ek.mul(&ddc).mul(&inv_tf).mul(&inv_tf));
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
