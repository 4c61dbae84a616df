//! The claims of the soundness campaign, one sampler each.

use super::{Claim, ClaimReport};
use crate::certificate::{Verdict, Verifier, VerifyOptions};
use crate::constraints::{BoxObstacle, CollisionConstraint, ContactConstraint};
use crate::control::{RobustController, TrackingBounds};
use crate::dynamics::{object_wrench, rnea, RneaInput};
use crate::interval::Interval;
use crate::model::{builtin, Model};
use crate::planner::{Method, Planner, PlannerSettings};
use crate::reach::{reach_iteration, ReachSettings};
use crate::sim::{check_state, sample_true_system, simulate_chain};
use crate::spatial::{Float, Intervals};
use crate::trajectory::{enclose_interval, DesiredState, Plan, PlanSettings};
use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Relative slack for float-evaluated true values (see the module docs).
pub const TRUTH_TOLERANCE: f64 = 1e-12;

/// Every claim of the campaign.
pub const CLAIMS: &[Claim] = &[
    Claim { name: "pz_operations", statement: "sum, product, sin, cos and reduction of random scalar PZs contain the operation applied to the true inputs at sampled points of the indeterminate box and remainders (interval-evaluated truth; an escape is a certain one)", weight: 40.0, run: pz_operations },
    Claim { name: "trajectory_enclosure", statement: "the PZ enclosure of q_d, q̇_d, q̈_d over T_i, sliced at k, contains the plan at every t ∈ T_i", weight: 40.0, run: trajectory_enclosure },
    Claim { name: "interval_rnea", statement: "the interval RNEA and contact wrench over a state box and the parameter box contain the float values at sampled states and true parameters", weight: 40.0, run: interval_rnea },
    Claim { name: "reach_wrench", statement: "the contact-wrench PZ of an iteration, sliced at k, contains the true wrench for sampled t, true parameters and tracking errors; h_sep, h_slip, h_tip stay below their sound bounds", weight: 8.0, run: reach_wrench },
    Claim { name: "occupancy", statement: "every sampled point of every collision box at a sampled executed configuration lies in its swept zonotope (a point obstacle there is never proved free)", weight: 8.0, run: occupancy },
    Claim { name: "closed_loop_tracking", statement: "closed-loop rollouts of the true system keep |e_j| ≤ ε_p and |ė_j| ≤ ε_v at every step", weight: 3.0, run: closed_loop_tracking },
    Claim { name: "input_bounds", statement: "closed-loop rollouts of the true system keep q, q̇ and the applied input u inside the P(k) ± R ranges (plus the input radius) that the joint, velocity and torque limit constraints are built on, for both input enclosures", weight: 3.0, run: input_bounds },
    Claim { name: "certificate_verification", statement: "a planning iteration's certificate that the independent verifier proves is never contradicted by a closed-loop rollout of the true system (contact, limits)", weight: 1.0, run: certificate_verification },
];

fn bounds(model: &Model) -> TrackingBounds {
    TrackingBounds::certified(model).expect("the built-in model has an embedded eigenvalue certificate")
}

fn random_start(r: &mut impl Rng, moving: bool) -> DesiredState {
    let s = if moving { 1.0 } else { 0.0 };
    DesiredState {
        q: vec![r.gen_range(-1.0..1.0), r.gen_range(-1.2..0.2), r.gen_range(-1.0..1.0), r.gen_range(-2.2..-1.0), r.gen_range(-1.0..1.0), r.gen_range(-0.5..1.5), r.gen_range(-1.0..1.0)],
        qd: (0..7).map(|_| s * r.gen_range(-0.3..0.3)).collect(),
        qdd: (0..7).map(|_| s * r.gen_range(-0.5..0.5)).collect(),
    }
}

fn random_k(r: &mut impl Rng, vertex: bool) -> Vec<f64> {
    (0..7).map(|_| if vertex { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect()
}

/// A point of the 2-norm ball of radius `b` in `n` dimensions (on the sphere if `surface`).
fn ball(r: &mut impl Rng, n: usize, b: f64, surface: bool) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    let scale = if surface { b } else { b * r.gen_range(0.0f64..1.0).powf(1.0 / n as f64) };
    v.iter().map(|x| x / norm * scale).collect()
}

fn in_interval(iv: Interval, v: f64) -> bool {
    let tol = TRUTH_TOLERANCE * (1.0 + v.abs());
    v >= iv.lo() - tol && v <= iv.hi() + tol
}

/// Counts, the first escape, and width ratios.
struct Tally {
    samples: u64,
    escapes: u64,
    first: Option<String>,
    ratio_sum: f64,
    ratios: u64,
}

impl Tally {
    fn new() -> Self {
        Tally { samples: 0, escapes: 0, first: None, ratio_sum: 0.0, ratios: 0 }
    }
    fn check(&mut self, ok: bool, what: impl FnOnce() -> String) {
        self.samples += 1;
        if !ok {
            self.escapes += 1;
            if self.first.is_none() {
                self.first = Some(what());
            }
        }
    }
    fn ratio(&mut self, width: f64, range: f64) {
        if range > 1e-9 && width.is_finite() {
            self.ratio_sum += width / range;
            self.ratios += 1;
        }
    }
    fn merge(mut self, o: Tally) -> Tally {
        self.samples += o.samples;
        self.escapes += o.escapes;
        self.first = self.first.or(o.first);
        self.ratio_sum += o.ratio_sum;
        self.ratios += o.ratios;
        self
    }
    fn report(self, name: &str, seed: u64) -> ClaimReport {
        let statement = CLAIMS.iter().find(|c| c.name == name).map_or("", |c| c.statement).to_string();
        ClaimReport { name: name.into(), statement, samples: self.samples, escapes: self.escapes, tightness: (self.ratios > 0).then(|| self.ratio_sum / self.ratios as f64), reproducer: self.first, seed, seconds: 0.0 }
    }
}

/// Run `batches` independent batches in parallel (each with its own seeded
/// generator, so results do not depend on the thread count) until about
/// `samples` samples are checked.
fn batched(seed: u64, samples: u64, per_batch: u64, f: impl Fn(&mut ChaCha8Rng, u64) -> Tally + Sync) -> Tally {
    let batches = samples.div_ceil(per_batch.max(1)).max(1);
    (0..batches).into_par_iter().map(|b| f(&mut ChaCha8Rng::seed_from_u64(seed.wrapping_add(b.wrapping_mul(0x9e37_79b9))), b)).reduce(Tally::new, Tally::merge)
}

/// A random scalar PZ over `k_0..k_2` and two tracking indeterminates.
fn random_pz(r: &mut impl Rng) -> crate::pz::Pz<1> {
    use crate::pz::IndetId;
    let pool = [IndetId::k(0), IndetId::k(1), IndetId::k(2), IndetId::tracking_pos(0), IndetId::tracking_pos(1)];
    let scale = [1e-3, 1.0, 30.0][r.gen_range(0..3)];
    let terms: Vec<(Vec<(IndetId, u8)>, [f64; 1])> = (0..r.gen_range(0..6))
        .map(|_| {
            let mut m: Vec<(IndetId, u8)> = Vec::new();
            for v in pool {
                if r.gen_bool(0.35) {
                    m.push((v, r.gen_range(1..=3)));
                }
            }
            if m.is_empty() {
                m.push((pool[r.gen_range(0..pool.len())], 1));
            }
            (m, [scale * r.gen_range(-1.0..1.0)])
        })
        .collect();
    let rem = if r.gen_bool(0.5) { 0.0 } else { scale * r.gen_range(0.0..0.1) };
    crate::pz::Pz::from_terms([scale * r.gen_range(-1.0..1.0)], &terms, [rem]).expect("finite terms")
}

fn pz_operations(seed: u64, samples: u64) -> ClaimReport {
    use crate::pz::{IndetId, Pz, ReduceOptions, TaylorOptions};
    let pool = [IndetId::k(0), IndetId::k(1), IndetId::k(2), IndetId::tracking_pos(0), IndetId::tracking_pos(1)];
    // One batch: one pair of PZs, five operations, 20 points each.
    let t = batched(seed, samples, 100, |r, b| {
        let mut t = Tally::new();
        let (p, q) = (random_pz(r), random_pz(r));
        let taylor = TaylorOptions { degree: r.gen_range(0..4), ..TaylorOptions::default() };
        let reduce = ReduceOptions { max_monomials: r.gen_range(0..4), ..ReduceOptions::default() };
        let outs: [(&str, Pz<1>); 5] = [("sum", p.add(&q)), ("product", p.mul(&q)), ("sin", p.sin(&taylor)), ("cos", p.cos(&taylor)), ("reduce", p.reduce(&reduce))];
        // The polynomial part of an input at a point, enclosed rigorously
        // (slicing a copy without remainder), plus a point of its remainder.
        let value = |pz: &Pz<1>, at: &[(IndetId, f64)], rem: f64| -> Interval {
            let terms: Vec<(Vec<(IndetId, u8)>, [f64; 1])> = (0..pz.len()).map(|i| (pz.monomial(i), pz.coeff(i))).collect();
            let bare = Pz::from_terms(pz.center(), &terms, [0.0]).expect("finite");
            bare.slice(at).expect("point in the box").to_interval() + Interval::point(rem)
        };
        for _ in 0..20 {
            let vertex = r.gen_bool(0.25);
            let at: Vec<(IndetId, f64)> = pool.iter().map(|&v| (v, if vertex { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..=1.0) })).collect();
            let pick = |r: &mut ChaCha8Rng, rem: f64| if rem == 0.0 { 0.0 } else if vertex { [-rem, rem][r.gen_range(0..2)] } else { r.gen_range(-rem..=rem) };
            let (rp, rq) = (pick(r, p.remainder()[0]), pick(r, q.remainder()[0]));
            let (vp, vq) = (value(&p, &at, rp), value(&q, &at, rq));
            for (name, out) in &outs {
                let truth = match *name {
                    "sum" => vp + vq,
                    "product" => vp * vq,
                    "sin" => vp.sin(),
                    "cos" => vp.cos(),
                    _ => vp,
                };
                let enclosure = out.slice(&at).map(|s| s.to_interval()).unwrap_or(Interval::ENTIRE);
                t.check(truth.intersection(enclosure).is_some(), || format!("batch {b}: {name} of p = {p:?}, q = {q:?} at {at:?} (remainder points {rp}, {rq}): truth {truth:?} outside {enclosure:?}"));
            }
        }
        t
    });
    t.report("pz_operations", seed)
}

fn trajectory_enclosure(seed: u64, samples: u64) -> ClaimReport {
    // One batch: one start, one interval, 20 (k, t) draws × 7 joints × 3 quantities.
    let t = batched(seed, samples, 420, |r, b| {
        let mut t = Tally::new();
        let start = random_start(r, true);
        let settings = PlanSettings::for_joints(7);
        let i = r.gen_range(0..settings.n_t);
        let enc = enclose_interval(&start, &settings, i);
        for d in 0..20 {
            let k = random_k(r, d % 4 == 0);
            let plan = Plan::new(start.clone(), k.clone(), &settings);
            let time = (enc.t.lo() + r.gen_range(0.0..=1.0) * (enc.t.hi() - enc.t.lo())).clamp(enc.t.lo(), enc.t.hi());
            let (q, qd, qdd) = plan.eval(time);
            for j in 0..7 {
                for (name, pz, v) in [("q", &enc.q[j], q[j]), ("qd", &enc.qd[j], qd[j]), ("qdd", &enc.qdd[j], qdd[j])] {
                    let iv = pz.slice_k(&k).map(|s| s.sliced.to_interval()).unwrap_or(Interval::ENTIRE);
                    t.check(in_interval(iv, v), || format!("batch {b}: start {start:?}, interval {i}, k {k:?}, t {time}: {name}[{j}] = {v} outside {iv:?}"));
                }
            }
        }
        t
    });
    t.report("trajectory_enclosure", seed)
}

fn interval_rnea(seed: u64, samples: u64) -> ClaimReport {
    let model = builtin();
    // One batch: one box, one interval RNEA, 40 float samples × (7 torques + 6 wrench components).
    let t = batched(seed, samples, 520, |r, b| {
        let mut t = Tally::new();
        let c = random_start(r, true);
        let w = [r.gen_range(0.0..0.05), r.gen_range(0.0..0.2), r.gen_range(0.0..0.5)];
        let boxed = |v: &[f64], w: f64| -> Vec<Interval> { v.iter().map(|&x| Interval::new(x - w, x + w).expect("finite")).collect() };
        let (q, qd, qdd) = (boxed(&c.q, w[0]), boxed(&c.qd, w[1]), boxed(&c.qdd, w[2]));
        let params = model.interval_params(&Intervals);
        let tau = rnea(&Intervals, &model, &params, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true }).tau;
        let (f, m) = object_wrench(&Intervals, &model, &params, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true });
        let mut lo = [f64::INFINITY; 7];
        let mut hi = [f64::NEG_INFINITY; 7];
        for s in 0..40 {
            let vertex = s % 4 == 0;
            let pick = |r: &mut ChaCha8Rng, iv: &[Interval]| -> Vec<f64> { iv.iter().map(|x| if vertex { [x.lo(), x.hi()][r.gen_range(0..2)] } else { r.gen_range(x.lo()..=x.hi()) }).collect() };
            let (sq, sqd, sqdd) = (pick(r, &q), pick(r, &qd), pick(r, &qdd));
            let sys = sample_true_system(&model, r, vertex);
            let st = rnea(&Float, &model, &sys.params, &RneaInput { q: &sq, qd: &sqd, qd_aux: None, qdd: &sqdd, gravity: true }).tau;
            let (sf, sm) = object_wrench(&Float, &model, &sys.params, &RneaInput { q: &sq, qd: &sqd, qd_aux: None, qdd: &sqdd, gravity: true });
            for j in 0..7 {
                t.check(in_interval(tau[j], st[j]), || format!("batch {b}: tau[{j}] = {} outside {:?} at q {sq:?}", st[j], tau[j]));
                lo[j] = lo[j].min(st[j]);
                hi[j] = hi[j].max(st[j]);
            }
            for c in 0..3 {
                t.check(in_interval(f.0[c], sf[c]), || format!("batch {b}: force[{c}] = {} outside {:?}", sf[c], f.0[c]));
                t.check(in_interval(m.0[c], sm[c]), || format!("batch {b}: moment[{c}] = {} outside {:?}", sm[c], m.0[c]));
            }
        }
        t.ratio(tau[1].width(), hi[1] - lo[1]);
        t
    });
    t.report("interval_rnea", seed)
}

fn reach_settings(model: &Model, n_t: usize, occupancy: bool) -> ReachSettings {
    let mut s = ReachSettings::for_model(model);
    s.plan.n_t = n_t;
    s.input = false;
    s.occupancy_generators = if occupancy { 12 } else { 0 };
    s
}

fn reach_wrench(seed: u64, samples: u64) -> ClaimReport {
    let model = builtin();
    let tb = bounds(&model);
    let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
    // One batch: one iteration's sets (32 intervals), 1000 wrench samples × 9 checks.
    let t = batched(seed, samples, 9000, |r, b| {
        let mut t = Tally::new();
        let start = random_start(r, true);
        let s = reach_settings(&model, 32, false);
        let Ok(reach) = reach_iteration(&model, &start, &s, &tb) else { return t };
        let cons: Vec<ContactConstraint> = reach.intervals.iter().map(|i| ContactConstraint::new(i, 7, mu, radius, 0.01)).collect();
        let mut range = [f64::INFINITY, f64::NEG_INFINITY];
        for smp in 0..1000 {
            let vertex = smp % 4 == 0;
            let k = random_k(r, vertex);
            let plan = Plan::new(start.clone(), k.clone(), &s.plan);
            let i = r.gen_range(0..s.plan.n_t);
            let ti = reach.intervals[i].t;
            let time = (ti.lo() + r.gen_range(0.0..=1.0) * (ti.hi() - ti.lo())).clamp(ti.lo(), ti.hi());
            let (qd_, qdd_, qddd_) = plan.eval(time);
            let e = ball(r, 7, tb.eps_p, vertex);
            let ed = ball(r, 7, tb.eps_v, vertex);
            let da = ball(r, 7, reach.intervals[i].accel_dev, vertex);
            let q: Vec<f64> = (0..7).map(|j| qd_[j] - e[j]).collect();
            let qv: Vec<f64> = (0..7).map(|j| qdd_[j] - ed[j]).collect();
            let qa: Vec<f64> = (0..7).map(|j| qddd_[j] + da[j]).collect();
            let sys = sample_true_system(&model, r, vertex);
            let (f, n) = object_wrench(&Float, &model, &sys.params, &RneaInput { q: &q, qd: &qv, qd_aux: None, qdd: &qa, gravity: true });
            let iv = &reach.intervals[i];
            let fs = iv.wrench().force.slice_k(&k).map(|x| x.sliced.interval()).unwrap_or([Interval::ENTIRE; 3]);
            let ns = iv.wrench().moment.slice_k(&k).map(|x| x.sliced.interval()).unwrap_or([Interval::ENTIRE; 3]);
            let what = |c: &str| format!("batch {b}: start {start:?}, k {k:?}, interval {i}, t {time}: {c}");
            for c in 0..3 {
                t.check(in_interval(fs[c], f[c]), || what(&format!("force[{c}] {} outside {:?}", f[c], fs[c])));
                t.check(in_interval(ns[c], n[c]), || what(&format!("moment[{c}] {} outside {:?}", n[c], ns[c])));
            }
            range = [range[0].min(f[2]), range[1].max(f[2])];
            let h = [-f[2] + 0.01, f[0] * f[0] + f[1] * f[1] - mu * mu * f[2] * f[2], n[0] * n[0] + n[1] * n[1] - radius * radius * f[2] * f[2]];
            let sound = cons[i].sound_upper(&k);
            let tol = |x: f64| TRUTH_TOLERANCE * (1.0 + x.abs());
            t.check(h[0] <= sound.sep + tol(h[0]), || what(&format!("h_sep {} above {}", h[0], sound.sep)));
            t.check(h[1] <= sound.slip + tol(h[1]), || what(&format!("h_slip {} above {}", h[1], sound.slip)));
            t.check(h[2] <= sound.tip + tol(h[2]), || what(&format!("h_tip {} above {}", h[2], sound.tip)));
        }
        // Width of f_z over all k (interval 16) against the sampled range of f_z.
        t.ratio(reach.intervals[16].wrench().force.interval()[2].width(), range[1] - range[0]);
        t
    });
    t.report("reach_wrench", seed)
}

fn occupancy(seed: u64, samples: u64) -> ClaimReport {
    let model = builtin();
    let tb = bounds(&model);
    // One batch: one iteration's swept boxes (16 intervals), 200 configurations × every box × 4 points, each checked by the zonotope and by the screen (the sample target counts the points).
    let t = batched(seed, samples, 8800, |r, b| {
        let mut t = Tally::new();
        let start = random_start(r, true);
        let s = reach_settings(&model, 16, true);
        let Ok(reach) = reach_iteration(&model, &start, &s, &tb) else { return t };
        let state_boxes: Vec<Vec<Interval>> = reach.intervals.iter().map(|iv| iv.q.iter().map(|p| p.to_interval()).collect()).collect();
        for _ in 0..200 {
            let vertex = r.gen_bool(0.25);
            let k = random_k(r, vertex);
            let plan = Plan::new(start.clone(), k.clone(), &s.plan);
            let i = r.gen_range(0..s.plan.n_t);
            let ti = reach.intervals[i].t;
            let time = (ti.lo() + r.gen_range(0.0..=1.0) * (ti.hi() - ti.lo())).clamp(ti.lo(), ti.hi());
            // The occupancy covers every tracking error in the ε_p box.
            let q: Vec<f64> = plan.eval(time).0.iter().map(|x| x + if vertex { [-tb.eps_p, tb.eps_p][r.gen_range(0..2)] } else { r.gen_range(-tb.eps_p..=tb.eps_p) }).collect();
            let frames = crate::dynamics::frame_poses(&model, &q);
            for (bi, bx) in model.collision_boxes.iter().enumerate() {
                let Some(f) = frames.iter().find(|f| f.link == bx.link) else { continue };
                let Some(occ) = reach.intervals[i].occupancy.get(bi).filter(|o| o.link == bx.link) else { continue };
                for _ in 0..4 {
                    let y: [f64; 3] = std::array::from_fn(|c| if r.gen_bool(0.5) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..=1.0) } * bx.half_extents[c]);
                    let local = [bx.center[0] + y[0], bx.center[1] + y[1], bx.center[2] + y[2]];
                    let w = crate::spatial::mat_vec(&f.r, &local);
                    let p = [f.p[0] + w[0], f.p[1] + w[1], f.p[2] + w[2]];
                    // A tiny obstacle at the point: "free" there would be wrong.
                    let point = BoxObstacle::axis_aligned(p, [1e-9; 3]);
                    let free = CollisionConstraint::new(occ, &point).proves_free(&k);
                    t.check(!free, || format!("batch {b}: start {start:?}, k {k:?}, interval {i}, box {bi} ({}): point {p:?} proved outside its swept volume", bx.link));
                    // Nor may the interval screen clear the box of it.
                    let near = crate::reach::boxes_near_obstacles(&model, &state_boxes[i], &[point]);
                    t.check(near[bi], || format!("batch {b}: start {start:?}, k {k:?}, interval {i}, box {bi} ({}): the occupancy screen cleared the box of its own point {p:?}", bx.link));
                }
            }
        }
        t
    });
    t.report("occupancy", seed)
}

/// A rollout that stops early (a controller premise failed, or the mass
/// matrix was not positive definite) voids the guarantee: an escape.
fn check_rollout_ran<T>(t: &mut Tally, run: &crate::error::Result<T>, context: impl FnOnce() -> String) {
    t.check(run.is_ok(), || format!("{}: the rollout stopped: {}", context(), run.as_ref().err().map(|e| e.to_string()).unwrap_or_default()));
}

fn closed_loop_tracking(seed: u64, samples: u64) -> ClaimReport {
    let model = builtin();
    let tb = bounds(&model);
    // One batch: one rollout of one plan (2 s at 2 ms) × 7 joints × 2 errors.
    let t = batched(seed, samples, 14_000, |r, b| {
        let mut t = Tally::new();
        let start = random_start(r, true);
        let vertex = b % 2 == 0;
        let settings = PlanSettings::for_joints(7);
        let plan = Plan::new(start.clone(), random_k(r, vertex), &settings);
        let sys = sample_true_system(&model, r, vertex);
        let ctrl = RobustController::new(&model, tb);
        let run = simulate_chain(&ctrl, &sys.params, std::slice::from_ref(&plan), settings.t_p, 2e-3, |s| {
            for j in 0..7 {
                let (e, ed) = ((s.q_des[j] - s.q[j]).abs(), (s.qd_des[j] - s.qd[j]).abs());
                t.check(e <= tb.eps_p, || format!("batch {b}: start {start:?}, k {:?}, t {}: |e_{j}| = {e} > ε_p", plan.k, s.t));
                t.check(ed <= tb.eps_v, || format!("batch {b}: start {start:?}, k {:?}, t {}: |ė_{j}| = {ed} > ε_v", plan.k, s.t));
            }
        });
        check_rollout_ran(&mut t, &run, || format!("batch {b}: start {start:?}"));
        t
    });
    t.report("closed_loop_tracking", seed)
}

fn input_bounds(seed: u64, samples: u64) -> ClaimReport {
    use crate::constraints::{limit_constraints, LimitKind};
    let model = builtin();
    let tb = bounds(&model);
    // One batch: one iteration's sets (16 intervals), one rollout at 2 ms.
    let t = batched(seed, samples, 20_000, |r, b| {
        let mut t = Tally::new();
        let start = random_start(r, true);
        let mut s = reach_settings(&model, 16, false);
        s.input = true;
        s.input_by_intervals = b % 2 == 1;
        let Ok(reach) = reach_iteration(&model, &start, &s, &tb) else { return t };
        let k = random_k(r, b % 4 == 0);
        let plan = Plan::new(start.clone(), k.clone(), &s.plan);
        let limits: Vec<_> = reach.intervals.iter().map(|iv| limit_constraints(&model, iv)).collect();
        let sys = sample_true_system(&model, r, b % 2 == 0);
        let ctrl = RobustController::new(&model, tb);
        let run = simulate_chain(&ctrl, &sys.params, std::slice::from_ref(&plan), s.plan.t_p, 2e-3, |st| {
            if st.t >= s.plan.t_f {
                return;
            }
            let i = ((st.t / s.plan.t_f * s.plan.n_t as f64) as usize).min(s.plan.n_t - 1);
            for c in &limits[i] {
                let (value, extra) = match c.kind {
                    LimitKind::PositionUpper | LimitKind::PositionLower => (st.q[c.joint], 0.0),
                    LimitKind::Velocity => (st.qd[c.joint], 0.0),
                    LimitKind::Torque => (st.u[c.joint], reach.intervals[i].input_radius),
                };
                let p = c.comp.poly.eval_interval(&k);
                let range = p + Interval::centered(0.0, c.comp.radius + extra);
                t.check(in_interval(range, value), || format!("batch {b}: start {start:?}, k {k:?}, t {}: {:?} of joint {} = {value} outside {range:?}", st.t, c.kind, c.joint));
            }
        });
        check_rollout_ran(&mut t, &run, || format!("batch {b}: start {start:?}"));
        t
    });
    t.report("input_bounds", seed)
}

fn certificate_verification(seed: u64, samples: u64) -> ClaimReport {
    let model = builtin();
    let tb = bounds(&model);
    let verifier = Verifier::new(&model, tb.sigma_m, tb.sigma_max, VerifyOptions::default());
    // One batch: plan one iteration from a random rest state toward a random
    // waypoint; if certified and verified, roll it out on a true system and
    // check every step (contact, limits) on the true model.
    let sampler = crate::planner::hlp::LevelSampler::new(&model, &crate::planner::hlp::LevelSettings::default());
    let t = batched(seed, samples, 2000, |r, b| {
        let mut t = Tally::new();
        // A level rest pose (the object rests on the tray), as trials start.
        let Some(q0) = (0..50).find_map(|_| sampler.sample(&model, r, None)) else { return t };
        let start = DesiredState::at_rest(q0);
        let waypoint: Vec<f64> = start.q.iter().map(|x| x + r.gen_range(-0.1..0.1)).collect();
        let mut settings = PlannerSettings::for_model(&model, Method::Waitr);
        settings.time_limit = Some(std::time::Duration::from_secs(120));
        let planner = Planner::new(&model, tb, settings, Vec::new());
        let Ok(out) = planner.plan_iteration(0, &start, &waypoint, &[0.0; 7]) else { return t };
        let Some(plan) = out.plan else { return t };
        let report = verifier.verify_all(std::slice::from_ref(&out.certificate));
        if report[0].verdict != Verdict::Proved {
            return t;
        }
        let sys = sample_true_system(&model, r, b % 2 == 0);
        let ctrl = RobustController::new(&model, tb);
        let run = simulate_chain(&ctrl, &sys.params, std::slice::from_ref(&plan), plan.t_f, 1e-3, |s| {
            let v = check_state(&model, &sys, &[], &s.q, &s.qd, &s.qdd, &s.u);
            t.check(v.is_none(), || format!("batch {b}: start {:?}, k {:?}, t {}: {:?} on a Proved certificate", start.q, plan.k, s.t, v));
        });
        check_rollout_ran(&mut t, &run, || format!("batch {b}: start {start:?}"));
        t
    });
    t.report("certificate_verification", seed)
}
