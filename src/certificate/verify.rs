//! The independent verifier: re-proves a certificate's claims from the model
//! and the certificate's inputs alone, by interval arithmetic with time
//! bisection, and tries to refute them by sampling true values in floats.
//!
//! Layering (enforced by `tests/verify.rs`): this file imports only the
//! interval type, the model, the dynamics, the float plan and its interval
//! evaluation, the control bounds, the float/interval/interval-dual algebras
//! (the last, `spatial/interval_dual.rs`, built on the interval type alone),
//! the error type and the certificate format. It never touches the
//! polynomial zonotopes, the reachable sets, the constraint code or the
//! planner, so a bug there cannot prove itself right here.
//!
//! The contact families are bounded per cell by the smaller of the plain
//! interval evaluation and a mean-value (first-order) form whose Jacobian
//! enclosures come from the interval dual algebra through the same RNEA
//! ([`Verifier::contact_bounds`]); its first-order terms also use the
//! 2-norm balls that the tracking errors and the acceleration deviation lie
//! in ([`ErrorBalls`]), as the planner's claims do.
//!
//! Per time interval `T_i` and family the answer is
//! - `Refuted` when a sampled true value (a point of the claim's domain,
//!   evaluated in floats) is positive or above the claimed bound, when the
//!   claimed bound itself is positive, or when an input check fails;
//! - `Proved` when the verifier's own sound upper bound is `≤ 0` (`< 0` for
//!   collision: touching is a collision);
//! - `Unknown` otherwise.
//!
//! Proof: `proofs/certificate_verifier.md`.

use super::format::{Bound, BoxObstacle, Certificate, IntervalBounds, FAMILIES};
use crate::control::{coriolis_norm_bound, Gains, MismatchBound, TrackingBounds, ROUNDING_ALLOWANCE};
use crate::dynamics::{frame_poses, object_wrench, rnea, RneaInput};
use crate::interval::round::{add_up, mul_up, sqrt_up, sub_up};
use crate::interval::{IMat3, IVec3, Interval};
use crate::model::{BodyParams, Inertial, Model};
use crate::spatial::interval_dual::MAX_VARS;
use crate::spatial::{cross, Algebra, Float, IDual, IntervalDuals, Intervals, Vec3};
use crate::trajectory::{enclose_plan_interval, DesiredState, Plan, PlanSettings};
use std::time::Instant;

/// Three-valued answer; the order is "how bad" (`Proved < Unknown < Refuted`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub enum Verdict {
    Proved,
    Unknown,
    Refuted,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Proved => "Proved",
            Verdict::Unknown => "Unknown",
            Verdict::Refuted => "Refuted",
        })
    }
}

/// Budget of the verifier.
#[derive(Clone, Debug)]
pub struct VerifyOptions {
    /// Deepest time bisection of one interval (`2^depth` pieces at most).
    pub max_depth: u32,
    /// Time bisections of a piece before its tracking-error box is split
    /// (default 0: with the mean-value form the state box is the better
    /// split; time is split after the state depth is exhausted).
    pub time_depth: u32,
    /// Deepest bisection of the tracking-error box (one dimension per level,
    /// the dimensions ranked by how much collapsing each tightens the bound).
    pub state_depth: u32,
    /// Interval cells evaluated per certificate before refinement stops.
    pub max_cells: usize,
    /// Bound the contact families by the mean-value form (interval value at
    /// the cell's midpoint plus the interval Jacobian over the cell times the
    /// cell's offsets, from the [`IntervalDuals`] algebra) intersected with
    /// the plain interval evaluation. `false`: the plain evaluation only.
    pub mean_value: bool,
    /// Use the 2-norm balls of the tracking errors and of the acceleration
    /// deviation (what the planner's claims cover) besides their boxes in
    /// the first-order terms ([`Verifier::contact_bounds_balls`]).
    pub balls: bool,
}

impl Default for VerifyOptions {
    /// 16,000 cells: with 8,000, 3 of the 14,015 certificates of the
    /// experiment of `79f8b9f` ran out of budget (plans close to an
    /// obstacle), and they are proved with 8,060–8,862.
    fn default() -> Self {
        VerifyOptions { max_depth: 16, time_depth: 0, state_depth: 16, max_cells: 16_000, mean_value: true, balls: true }
    }
}

/// One family's answer over all intervals of a certificate.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FamilyReport {
    pub verdict: Verdict,
    /// `false` for contact families of an `armour` certificate (not claimed).
    pub required: bool,
    /// The verifier's sound upper bound, maximum over the intervals.
    pub bound: Option<f64>,
    /// Largest sampled true value.
    pub sampled: Option<f64>,
    /// Largest claimed upper bound.
    pub claimed: Option<f64>,
    /// Whether the verifier's own bound is at most the claimed bound in every
    /// interval that records one (informational: `Proved` certifies the
    /// constraint `≤ 0`, while a claimed bound below the true value is only
    /// caught by sampling). Not meaningful for collision.
    pub claims_confirmed: bool,
    /// First interval whose answer is not `Proved`.
    pub first_interval: Option<usize>,
    pub reason: Option<String>,
}

impl FamilyReport {
    fn new(required: bool) -> Self {
        FamilyReport { verdict: Verdict::Proved, required, bound: None, sampled: None, claimed: None, claims_confirmed: true, first_interval: None, reason: None }
    }

    fn note(&mut self, verdict: Verdict, interval: Option<usize>, reason: String) {
        // Keep the first interval of the worst verdict.
        if verdict > self.verdict || (verdict == self.verdict && verdict != Verdict::Proved && self.reason.is_none()) {
            self.verdict = verdict;
            self.first_interval = interval;
            self.reason = Some(reason);
        }
    }
}

/// The answer for one certificate.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CertificateReport {
    pub iteration: usize,
    pub decision: String,
    pub verdict: Verdict,
    /// Families in [`FAMILIES`] order (empty for a brake that continues a plan).
    pub families: Vec<(String, FamilyReport)>,
    /// Input and consistency checks that failed (each refutes the certificate).
    pub checks: Vec<String>,
    /// For a brake: the iteration whose plan it continues.
    pub continues: Option<usize>,
    /// The verifier's own sound upper bound of every family per interval
    /// ([`FAMILIES`] order; `−∞` where not evaluated). For collision the value
    /// is a separation certificate, not a distance: negative iff proved apart.
    #[serde(skip)]
    pub own_bounds: Vec<[f64; 7]>,
    /// Interval cells evaluated.
    pub cells: usize,
    pub seconds: f64,
}

impl CertificateReport {
    /// One line naming the first thing that is not proved.
    pub fn failure(&self) -> Option<String> {
        if self.verdict == Verdict::Proved {
            return None;
        }
        if let Some(c) = self.checks.first() {
            return Some(format!("check: {c}"));
        }
        for (name, f) in &self.families {
            if f.verdict == self.verdict {
                let at = f.first_interval.map(|i| format!(" (interval {i})")).unwrap_or_default();
                return Some(format!("{name}{at}: {}", f.reason.as_deref().unwrap_or("undecided")));
            }
        }
        self.continues.map(|c| format!("continues the plan of iteration {c}, which is {}", self.verdict))
    }

    fn refuted(iteration: usize, decision: &str, checks: Vec<String>, t0: Instant) -> Self {
        CertificateReport { iteration, decision: decision.into(), verdict: Verdict::Refuted, families: Vec::new(), checks, continues: None, own_bounds: Vec::new(), cells: 0, seconds: t0.elapsed().as_secs_f64() }
    }
}

const SEP: usize = 0;
const SLIP: usize = 1;
const TIP: usize = 2;
const COLL: usize = 3;
const JPOS: usize = 4;
const JVEL: usize = 5;
const TORQ: usize = 6;
const NF: usize = 7;

/// Is a family value proved safe? (Collision needs strict separation.)
fn safe(family: usize, v: f64) -> bool {
    if family == COLL {
        v < 0.0
    } else {
        v <= 0.0
    }
}

/// What a plan certificate's checks need, fixed per certificate.
struct PlanCtx<'c> {
    plan: Plan,
    tb: TrackingBounds,
    mu: f64,
    rho: f64,
    margin: f64,
    obstacles: &'c [BoxObstacle],
    /// Contact families required.
    contact: bool,
    nt: usize,
}

/// A piece of one interval's domain: a time range (in `s = t/t_f`) and
/// sub-boxes of the normalised tracking errors. The state is
/// `q = q_d + ε_p x_p`, `q̇ = q̇_d + ε_v x_v`, `q̈ = q̈_d + a_ref x_a` with
/// `x ∈ [−1, 1]^n` each, where `a_ref` is the acceleration bound of the
/// whole interval (fixed, so that halves of a cell cover it); each cell
/// intersects its acceleration box with its own, smaller, bound `±a`.
#[derive(Clone, Debug)]
struct Cell {
    s: Interval,
    xp: Vec<Interval>,
    xv: Vec<Interval>,
    xa: Vec<Interval>,
    /// `None` at the root (which computes it).
    a_ref: Option<f64>,
}

impl Cell {
    fn whole(s: Interval, n: usize) -> Self {
        Cell { s, xp: vec![Interval::UNIT; n], xv: vec![Interval::UNIT; n], xa: vec![Interval::UNIT; n], a_ref: None }
    }

    /// Dimension `d` of the state part: `0..n` positions, `n..2n`
    /// velocities, `2n..3n` accelerations.
    fn dim(&mut self, d: usize) -> &mut Interval {
        let n = self.xp.len();
        match d / n {
            0 => &mut self.xp[d],
            1 => &mut self.xv[d - n],
            _ => &mut self.xa[d - 2 * n],
        }
    }

    /// The two halves along dimension `d` (`None` if it cannot be split).
    fn split(&self, d: Option<usize>) -> Option<(Cell, Cell)> {
        let (mut a, mut b) = (self.clone(), self.clone());
        let iv = match d {
            None => self.s,
            Some(d) => *a.dim(d),
        };
        let m = iv.mid();
        let (lo, hi) = (Interval::new(iv.lo(), m).ok()?, Interval::new(m, iv.hi()).ok()?);
        if lo == iv || hi == iv {
            return None;
        }
        match d {
            None => {
                a.s = lo;
                b.s = hi;
            }
            Some(d) => {
                *a.dim(d) = lo;
                *b.dim(d) = hi;
            }
        }
        Some((a, b))
    }
}

/// The tracking-error structure of a state set (MATH §5a, Lemma 7 in the
/// 2-norm): block `b` (`q`, `q̇`, `q̈`) is `desired[b] + e` with `e` in the box
/// `errors[b]` **and** in the 2-ball of radius `radius[b]`. The proof of
/// `proofs/reach_wrench.md` (b), (c) gives `‖e‖₂ ≤ ε_p`, `‖ė‖₂ ≤ ε_v` and
/// `‖q̈ − q̈_d‖₂ ≤ a`; the planner's claims cover exactly these balls.
#[derive(Clone, Debug)]
pub struct ErrorBalls {
    pub desired: [Vec<Interval>; 3],
    pub errors: [Vec<Interval>; 3],
    pub radius: [f64; 3],
}

/// `±r ‖mag g‖₂` (rounded outward): encloses `g·e` for every `g` in the
/// interval vector and every `‖e‖₂ ≤ r`.
fn ball_dot(g: &[Interval], r: f64) -> Interval {
    let m: Vec<f64> = g.iter().map(|x| x.mag()).collect();
    Interval::centered(0.0, mul_up(r, norm_up(&m)))
}

/// An upper bound of `λ_max(M)` over the symmetric interval matrix `M`
/// (Gershgorin: `max_j sup M_jj + Σ_{k≠j} mag M_jk`), at least 0, so that
/// `δᵀMδ ≤ bound · ‖δ‖₂²` for every `δ`.
fn lambda_max_up(mjk: &[Vec<Interval>]) -> f64 {
    let n = mjk.len();
    (0..n)
        .map(|j| (0..n).filter(|&k| k != j).fold(mjk[j][j].hi(), |acc, k| add_up(acc, mjk[j][k].mag())))
        .fold(0.0f64, f64::max)
}

/// The verifier for one model.
pub struct Verifier<'m> {
    model: &'m Model,
    sigma_m: f64,
    sigma_max: f64,
    opts: VerifyOptions,
    mismatch: MismatchBound,
    params_box: Vec<BodyParams<Intervals>>,
    /// The same box as derivative-free constants of the dual algebra.
    params_box_dual: Vec<BodyParams<IntervalDuals>>,
    params_nominal: Vec<BodyParams<Intervals>>,
    /// Float parameter sets inside the box, for refutation.
    samples: Vec<Vec<BodyParams<Float>>>,
    nominal_f: Vec<BodyParams<Float>>,
    /// Index into the frame list of each collision box's link (`None`: the
    /// link is not a frame of the model, e.g. a merged fixed child).
    box_frames: Vec<Option<usize>>,
}

fn norm_up(v: &[f64]) -> f64 {
    sqrt_up(v.iter().fold(0.0, |acc, &x| add_up(acc, mul_up(x, x))))
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Frame names of the model in `frame_poses` order.
fn frame_names(model: &Model) -> Vec<String> {
    let mut v = vec![model.base_link.clone()];
    v.extend(model.joints.iter().map(|j| j.body_name.clone()));
    if let Some(o) = &model.object {
        v.push(o.link_name.clone());
    }
    v
}

impl<'m> Verifier<'m> {
    /// `sigma_m`, `sigma_max`: the model's certified eigenvalue bounds of the
    /// mass matrix (from `dynamics::eigen_bounds_cached`).
    pub fn new(model: &'m Model, sigma_m: f64, sigma_max: f64, opts: VerifyOptions) -> Self {
        let nominal: Vec<Inertial> = model.bodies_nominal().cloned().collect();
        let boxes: Vec<_> = model.bodies_box().cloned().collect();
        // Samples: nominal, and every body's mass and inertia scaled together
        // to the low / high end of its box (a physical body: a scaled inertia
        // stays positive definite), when the scaled values lie in the box.
        let mut samples = vec![Model::params_from(&Float, &nominal)];
        for end in [0usize, 1] {
            let scaled: Vec<Inertial> = nominal
                .iter()
                .zip(&boxes)
                .map(|(n, b)| {
                    let m = if end == 0 { b.mass.lo() } else { b.mass.hi() };
                    let s = if n.mass > 0.0 { m / n.mass } else { 1.0 };
                    let inertia = n.inertia.map(|r| r.map(|x| x * s));
                    let fits = (0..3).all(|i| (0..3).all(|j| b.inertia.0[i][j].contains(inertia[i][j])));
                    Inertial { mass: m, com: n.com, inertia: if fits { inertia } else { n.inertia } }
                })
                .collect();
            samples.push(Model::params_from(&Float, &scaled));
        }
        let names = frame_names(model);
        let box_frames = model.collision_boxes.iter().map(|b| names.iter().position(|n| *n == b.link)).collect();
        Verifier {
            model,
            sigma_m,
            sigma_max,
            opts,
            mismatch: MismatchBound::new(model),
            params_box: model.interval_params(&Intervals),
            params_box_dual: model.interval_params(&IntervalDuals),
            params_nominal: model.nominal_params(&Intervals),
            nominal_f: Model::params_from(&Float, &nominal),
            samples,
            box_frames,
        }
    }

    /// Verify a file's certificates: the plans' own bounds in parallel (each
    /// depends on its certificate alone), then in order the checks that need
    /// the certificates before them (brakes and the chain of starts). The
    /// reports are those of a sequential pass but for their timings.
    pub fn verify_all(&self, certs: &[Certificate]) -> Vec<CertificateReport> {
        use rayon::prelude::*;
        let mut plans: Vec<Option<CertificateReport>> = certs
            .par_iter()
            .map(|c| {
                (c.decision == "plan").then(|| {
                    let t0 = Instant::now();
                    let mut r = self.verify_plan(c);
                    r.seconds = t0.elapsed().as_secs_f64();
                    r
                })
            })
            .collect();
        // The plan in force: (iteration, plan, t_p, verdict, brakes since).
        let mut in_force: Option<(usize, Plan, f64, Verdict, usize)> = None;
        let mut out = Vec::with_capacity(certs.len());
        for (c, own) in certs.iter().zip(&mut plans) {
            let t0 = Instant::now();
            // A plan's own bounds were timed above; the rest is timed here.
            let mut earlier = 0.0;
            let mut report = match c.decision.as_str() {
                "plan" => {
                    let mut r = own.take().expect("verified above");
                    earlier = r.seconds;
                    if let Some((it, prev, tp, _, brakes)) = &in_force {
                        let at = (*brakes as f64 + 1.0) * tp;
                        let (q, qd, qdd) = prev.eval(at);
                        let same = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y || (x - y).abs() <= 1e-12);
                        if !(same(&q, &c.start.q) && same(&qd, &c.start.qd) && same(&qdd, &c.start.qdd)) {
                            r.checks.push(format!("start is not the desired state of the plan of iteration {it} at t = {at}"));
                            r.verdict = Verdict::Refuted;
                        }
                    }
                    if let Some(k) = &c.k {
                        let settings = PlanSettings { t_p: c.t_p, t_f: c.t_f, n_t: c.n_t, eta: c.eta.clone() };
                        let n = k.len();
                        if c.start.q.len() == n && c.start.qd.len() == n && c.start.qdd.len() == n && c.eta.len() == n && c.t_f > 0.0 {
                            let start = DesiredState { q: c.start.q.clone(), qd: c.start.qd.clone(), qdd: c.start.qdd.clone() };
                            in_force = Some((c.iteration, Plan::new(start, k.clone(), &settings), c.t_p, r.verdict, 0));
                        }
                    }
                    r
                }
                "brake" => {
                    let mut checks = self.common_checks(c);
                    match &mut in_force {
                        Some((it, _, _, verdict, brakes)) => {
                            *brakes += 1;
                            let v = if checks.is_empty() { *verdict } else { Verdict::Refuted };
                            CertificateReport { iteration: c.iteration, decision: c.decision.clone(), verdict: v, families: Vec::new(), checks, continues: Some(*it), own_bounds: Vec::new(), cells: 0, seconds: 0.0 }
                        }
                        None => {
                            let at_rest = c.start.qd.iter().chain(&c.start.qdd).all(|&x| x == 0.0);
                            if !at_rest {
                                checks.push("a brake with no plan in force must start at rest".into());
                            }
                            if !checks.is_empty() {
                                CertificateReport::refuted(c.iteration, &c.decision, checks, t0)
                            } else {
                                // Holding still: the plan k = 0 from the rest start.
                                let mut hold = c.clone();
                                hold.k = Some(vec![0.0; c.start.q.len()]);
                                hold.intervals = Vec::new();
                                let r = self.verify_plan_claims(&hold, None);
                                let settings = PlanSettings { t_p: c.t_p, t_f: c.t_f, n_t: c.n_t, eta: c.eta.clone() };
                                let start = DesiredState { q: c.start.q.clone(), qd: c.start.qd.clone(), qdd: c.start.qdd.clone() };
                                in_force = Some((c.iteration, Plan::new(start, vec![0.0; c.start.q.len()], &settings), c.t_p, r.verdict, 0));
                                CertificateReport { decision: c.decision.clone(), ..r }
                            }
                        }
                    }
                }
                d => CertificateReport::refuted(c.iteration, &c.decision, vec![format!("decision {d:?} is neither \"plan\" nor \"brake\"")], t0),
            };
            report.seconds = earlier + t0.elapsed().as_secs_f64();
            out.push(report);
        }
        out
    }

    /// Checks every certificate must pass (model, method, timing, tracking,
    /// contact, obstacles).
    fn common_checks(&self, c: &Certificate) -> Vec<String> {
        let m = self.model;
        let n = m.dof();
        let mut bad = Vec::new();
        if c.model_digest != m.digest() {
            // The recorded source tells a user which model options to pass;
            // only the digest decides.
            bad.push(format!("model_digest {} is not the model's {} (a different model or parameter box; the certificate names model {:?}, verified against {:?}: pass the model options it was planned with)", c.model_digest, m.digest(), c.model, m.source));
        }
        if c.planning_digest != m.planning_digest() {
            bad.push(format!("planning_digest {} is not the model's {}", c.planning_digest, m.planning_digest()));
        }
        if c.method != "waitr" && c.method != "armour" {
            bad.push(format!("method {:?} is neither \"waitr\" nor \"armour\"", c.method));
        }
        if c.start.q.len() != n || c.start.qd.len() != n || c.start.qdd.len() != n || c.eta.len() != n {
            bad.push(format!("start and eta must have {n} entries (the model's joints)"));
            return bad;
        }
        if !c.start.q.iter().chain(&c.start.qd).chain(&c.start.qdd).all(|x| x.is_finite()) {
            bad.push("start is not finite".into());
        }
        if !(c.t_f.is_finite() && c.t_f > 0.0 && c.t_p.is_finite() && c.t_p > 0.0 && c.t_p <= c.t_f) {
            bad.push(format!("timing t_p = {}, t_f = {} must satisfy 0 < t_p ≤ t_f", c.t_p, c.t_f));
        }
        if c.n_t == 0 {
            bad.push("n_t must be positive".into());
        }
        if !c.eta.iter().all(|x| x.is_finite() && *x >= 0.0) {
            bad.push("eta must be finite and non-negative".into());
        }
        let tr = &c.tracking;
        if !close(tr.sigma_m, self.sigma_m) || !close(tr.sigma_max, self.sigma_max) {
            bad.push(format!("sigma_m = {}, sigma_M = {} are not the model's certified bounds {}, {}", tr.sigma_m, tr.sigma_max, self.sigma_m, self.sigma_max));
        }
        match TrackingBounds::new(Gains { k_r: tr.k_r, v_m: tr.v_m, alpha: tr.alpha }, self.sigma_m, self.sigma_max) {
            Ok(tb) => {
                for (name, claimed, own) in [("eps", tr.eps, tb.eps), ("eps_p", tr.eps_p, tb.eps_p), ("eps_v", tr.eps_v, tb.eps_v)] {
                    if !(claimed >= own && claimed.is_finite()) {
                        bad.push(format!("tracking {name} = {claimed} is below the recomputed bound {own}"));
                    }
                }
            }
            Err(e) => bad.push(format!("tracking: {}", e.message())),
        }
        let ct = &c.contact;
        if !(ct.mu_s >= 0.0 && ct.mu_s <= m.contact.mu_s.lo()) {
            bad.push(format!("contact mu_s = {} must lie in [0, {}] (the model's lower end)", ct.mu_s, m.contact.mu_s.lo()));
        }
        if !(ct.patch_radius >= 0.0 && ct.patch_radius <= m.contact.patch_radius.lo()) {
            bad.push(format!("contact patch_radius = {} must lie in [0, {}]", ct.patch_radius, m.contact.patch_radius.lo()));
        }
        if !(ct.normal_margin > 0.0 && ct.normal_margin.is_finite()) {
            bad.push(format!("contact normal_margin = {} must be positive", ct.normal_margin));
        }
        for (i, o) in c.obstacles.iter().enumerate() {
            let finite = o.center.iter().chain(&o.half_extents).chain(o.rotation.iter().flatten()).all(|x| x.is_finite());
            if !finite || o.half_extents.iter().any(|&h| h < 0.0) {
                bad.push(format!("obstacle {i} is not a finite box with non-negative half-extents"));
            }
        }
        if c.method == "waitr" && !m.has_object() {
            bad.push("a waitr certificate needs a model with an object".into());
        }
        bad
    }

    /// Verify one plan certificate in isolation (no chain, no brake logic).
    pub fn verify_plan(&self, c: &Certificate) -> CertificateReport {
        let claims = if c.decision == "plan" { Some(c.intervals.as_slice()) } else { None };
        self.verify_plan_claims(c, claims)
    }

    /// The verifier's own bounds and sampled values for the plan `c.k` from
    /// `c.start`, ignoring the certificate's recorded bounds (what an honest
    /// planner may record; used by tests to build certificates).
    pub fn bound_plan(&self, c: &Certificate) -> CertificateReport {
        self.verify_plan_claims(c, None)
    }

    fn verify_plan_claims(&self, c: &Certificate, claims: Option<&[IntervalBounds]>) -> CertificateReport {
        let t0 = Instant::now();
        let mut checks = self.common_checks(c);
        let n = self.model.dof();
        let k = match &c.k {
            Some(k) if k.len() == n => k.clone(),
            _ => {
                checks.push(format!("k must have {n} entries"));
                return CertificateReport::refuted(c.iteration, &c.decision, checks, t0);
            }
        };
        if !k.iter().all(|x| (-1.0..=1.0).contains(x)) {
            checks.push("k must lie in [-1, 1]^n".into());
        }
        if let Some(cl) = claims {
            if cl.len() != c.n_t {
                checks.push(format!("{} intervals for n_t = {}", cl.len(), c.n_t));
            }
            for (i, b) in cl.iter().enumerate() {
                let (lo, hi) = (i as f64 * c.t_f / c.n_t as f64, (i + 1) as f64 * c.t_f / c.n_t as f64);
                let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * c.t_f.abs().max(1.0);
                if !(near(b.t[0], lo) && near(b.t[1], hi)) {
                    checks.push(format!("interval {i}: t = [{}, {}] is not T_{i} = [{lo}, {hi}]", b.t[0], b.t[1]));
                    break;
                }
                if let Some((f, _)) = b.families().iter().enumerate().find(|(_, x)| x.is_some_and(|x| !(x.margin == -x.upper) || x.upper.is_nan())) {
                    checks.push(format!("interval {i}: {} margin is not −upper", FAMILIES[f]));
                    break;
                }
            }
        }
        if !checks.is_empty() {
            return CertificateReport::refuted(c.iteration, &c.decision, checks, t0);
        }
        let tr = &c.tracking;
        let mut tb = TrackingBounds::new(Gains { k_r: tr.k_r, v_m: tr.v_m, alpha: tr.alpha }, self.sigma_m, self.sigma_max).expect("checked above");
        // The claim covers the certificate's (possibly larger) tracking boxes.
        tb.eps = tb.eps.max(tr.eps);
        tb.eps_p = tb.eps_p.max(tr.eps_p);
        tb.eps_v = tb.eps_v.max(tr.eps_v);
        let settings = PlanSettings { t_p: c.t_p, t_f: c.t_f, n_t: c.n_t, eta: c.eta.clone() };
        let start = DesiredState { q: c.start.q.clone(), qd: c.start.qd.clone(), qdd: c.start.qdd.clone() };
        let contact = c.method == "waitr";
        let ctx = PlanCtx { plan: Plan::new(start, k, &settings), tb, mu: c.contact.mu_s, rho: c.contact.patch_radius, margin: c.contact.normal_margin, obstacles: &c.obstacles, contact, nt: c.n_t };

        let mut fam: Vec<FamilyReport> = (0..NF).map(|f| FamilyReport::new(contact || f > TIP)).collect();
        let mut cells = 0usize;
        let mut own_bounds = Vec::with_capacity(c.n_t);
        // Collision boxes that cannot be placed make the collision family
        // undecidable whenever there is an obstacle.
        let unplaced: Vec<&str> = self.model.collision_boxes.iter().zip(&self.box_frames).filter(|(_, f)| f.is_none()).map(|(b, _)| b.link.as_str()).collect();
        for i in 0..c.n_t {
            let claim = claims.and_then(|cl| cl.get(i));
            let exact = Interval::new(i as f64, (i + 1) as f64).expect("ordered") / Interval::point(c.n_t as f64);
            let s_range = match claim {
                Some(b) => exact.hull(Interval::new(b.t[0], b.t[1]).map(|t| t / Interval::point(c.t_f)).unwrap_or(exact)),
                None => exact,
            };
            let s_range = Interval::new(s_range.lo().max(0.0), s_range.hi().min(1.0)).unwrap_or(exact);
            let sampled = self.sample_interval(&ctx, i);
            let claimed: [Option<Bound>; NF] = claim.map(|b| b.families()).unwrap_or([None; NF]);
            let need: [bool; NF] = std::array::from_fn(|f| fam[f].required);
            // Refining a family that a sample already refutes cannot change
            // its answer: bound it once, without bisection.
            // Nor can refining collision when a box cannot be placed.
            let placed = unplaced.is_empty() || ctx.obstacles.is_empty();
            // Nor can refining a family already Unknown in an earlier
            // interval (the certificate's answer is the worst over intervals):
            // its bound here stays the sound unrefined one.
            let refine: [bool; NF] = std::array::from_fn(|f| need[f] && fam[f].verdict == Verdict::Proved && sampled[f].0 <= 0.0 && (f != COLL || placed));
            let bounds = self.bound_cell(&ctx, &Cell::whole(s_range, n), (0, 0), need, refine, &mut None, &mut cells);
            own_bounds.push(bounds);
            for f in 0..NF {
                let r = &mut fam[f];
                if !r.required {
                    continue;
                }
                let (v, scale, at) = sampled[f];
                r.bound = Some(r.bound.map_or(bounds[f], |b| b.max(bounds[f])));
                r.sampled = Some(r.sampled.map_or(v, |s| s.max(v)));
                if let Some(b) = claimed[f] {
                    r.claimed = Some(r.claimed.map_or(b.upper, |x| x.max(b.upper)));
                    r.claims_confirmed &= f != COLL && bounds[f] <= b.upper;
                }
                let tol = 1e-9 * (1.0 + scale);
                if f == COLL && v > 1e-9 {
                    r.note(Verdict::Refuted, Some(i), format!("a sampled configuration at t = {at:.6} penetrates an obstacle by {v:.3e} m"));
                } else if f != COLL && v > tol {
                    r.note(Verdict::Refuted, Some(i), format!("sampled value {v:.6e} > 0 at t = {at:.6}"));
                }
                if let Some(b) = claimed[f] {
                    if b.upper > 0.0 {
                        r.note(Verdict::Refuted, Some(i), format!("the claimed bound {:.6e} is positive (the certificate admits a violation)", b.upper));
                    } else if f != COLL && v > b.upper + tol {
                        r.note(Verdict::Refuted, Some(i), format!("sampled value {v:.6e} at t = {at:.6} exceeds the claimed bound {:.6e}", b.upper));
                    }
                } else if claims.is_some() && f != COLL && (f <= TIP || f == TORQ) {
                    // Joint limits may be unrecorded for joints without
                    // limits, collision without reachable obstacles; the
                    // contact families and torque must be recorded.
                    r.note(Verdict::Refuted, Some(i), "no bound recorded".into());
                }
                if f == COLL && !ctx.obstacles.is_empty() && !unplaced.is_empty() {
                    r.note(Verdict::Unknown, Some(i), format!("collision boxes on {} are not on a frame of the model and cannot be placed", unplaced.join(", ")));
                } else if !safe(f, bounds[f]) {
                    r.note(Verdict::Unknown, Some(i), format!("own bound {:.6e} is not {} 0", bounds[f], if f == COLL { "<" } else { "≤" }));
                }
            }
        }
        let verdict = fam.iter().filter(|f| f.required).map(|f| f.verdict).max().unwrap_or(Verdict::Proved);
        let families = FAMILIES.iter().zip(fam).map(|(n, f)| (n.to_string(), f)).collect();
        CertificateReport { iteration: c.iteration, decision: c.decision.clone(), verdict, families, checks, continues: None, own_bounds, cells, seconds: t0.elapsed().as_secs_f64() }
    }

    /// Sound upper bounds of the families in `need` over the cell, those in
    /// `refine` refined by bisection (time first, then the tracking-error
    /// box, then time again): the maximum over a cover of the cell, and the
    /// smaller of that and the unrefined bound (both are sound).
    /// `depth = (time, state)` bisections so far; `ranking` is the order in
    /// which state dimensions are split (computed once per interval).
    #[allow(clippy::too_many_arguments)]
    fn bound_cell(&self, ctx: &PlanCtx<'_>, cell: &Cell, depth: (u32, u32), need: [bool; NF], refine: [bool; NF], ranking: &mut Option<Vec<usize>>, cells: &mut usize) -> [f64; NF] {
        *cells += 1;
        let (v, a, scores) = self.evaluate_cell(ctx, cell, need);
        let open: [bool; NF] = std::array::from_fn(|f| need[f] && refine[f] && !safe(f, v[f]));
        if !open.iter().any(|&x| x) || *cells >= self.opts.max_cells {
            return v;
        }
        let (td, sd) = depth;
        let o = &self.opts;
        // Only the dynamic families depend on the acceleration box and gain
        // from splitting the state; joint limits are exact in it already.
        let state_helps = open[SEP] || open[SLIP] || open[TIP] || open[TORQ] || open[COLL];
        let split_state = state_helps && sd < o.state_depth && (td >= o.time_depth.min(o.max_depth));
        let split = if split_state {
            if ranking.is_none() {
                // Only contact families open: rank by the mean-value form's
                // per-variable terms (no extra cells); otherwise by trial.
                let contact_only = (0..NF).all(|f| !open[f] || f == SEP || f == SLIP || f == TIP);
                *ranking = Some(match (&scores, contact_only) {
                    (Some(sc), true) => {
                        let mut order: Vec<(f64, usize)> = sc.iter().copied().zip(0..).collect();
                        order.sort_by(|a, b| b.0.total_cmp(&a.0));
                        order.iter().take(4).map(|&(_, d)| d).collect()
                    }
                    _ => self.rank_dimensions(ctx, cell, open, &v, a, cells),
                });
            }
            let r = ranking.as_ref().expect("set above");
            let d = r[sd as usize % r.len()];
            cell.split(Some(d)).map(|h| (h, (td, sd + 1)))
        } else if td < o.max_depth {
            cell.split(None).map(|h| (h, (td + 1, sd)))
        } else {
            None
        };
        let Some(((mut left, mut right), next)) = split else { return v };
        // Children keep the root's normalisation of the acceleration box.
        left.a_ref = cell.a_ref.or(a);
        right.a_ref = left.a_ref;
        let a = self.bound_cell(ctx, &left, next, open, open, ranking, cells);
        let b = self.bound_cell(ctx, &right, next, open, open, ranking, cells);
        std::array::from_fn(|f| if open[f] { v[f].min(a[f].max(b[f])) } else { v[f] })
    }

    /// State dimensions ordered by how much the open families' bounds drop
    /// when that dimension is collapsed to its midpoint (a heuristic: the
    /// order only steers the bisection, every piece is still bounded soundly).
    fn rank_dimensions(&self, ctx: &PlanCtx<'_>, cell: &Cell, open: [bool; NF], v: &[f64; NF], v_a: Option<f64>, cells: &mut usize) -> Vec<usize> {
        let n = cell.xp.len();
        let mut gain: Vec<(f64, usize)> = (0..3 * n)
            .map(|d| {
                let mut c = cell.clone();
                let mid = c.dim(d).mid();
                *c.dim(d) = Interval::point(mid);
                *cells += 1;
                c.a_ref = cell.a_ref.or(v_a);
                let (w, _, _) = self.evaluate_cell(ctx, &c, open);
                let g: f64 = (0..NF).filter(|&f| open[f]).map(|f| (v[f] - w[f]) / v[f].abs().max(1e-12)).filter(|x| x.is_finite()).sum();
                (g, d)
            })
            .collect();
        gain.sort_by(|a, b| b.0.total_cmp(&a.0));
        // Keep the dimensions that matter (cycling through them as the depth grows).
        let keep: Vec<usize> = gain.iter().take(4).filter(|(g, _)| *g > 0.0).map(|&(_, d)| d).collect();
        if keep.is_empty() {
            vec![gain[0].1]
        } else {
            keep
        }
    }

    /// One interval-arithmetic evaluation of the families over a cell.
    /// Families not in `need` come back as `−∞`.
    /// Also returns the acceleration bound `a` of the cell (if computed).
    fn evaluate_cell(&self, ctx: &PlanCtx<'_>, cell: &Cell, need: [bool; NF]) -> ([f64; NF], Option<f64>, Option<Vec<f64>>) {
        let m = self.model;
        let tb = &ctx.tb;
        let mut out = [f64::NEG_INFINITY; NF];
        let d = enclose_plan_interval(&ctx.plan, cell.s);
        let (ep, ev) = (Interval::point(tb.eps_p), Interval::point(tb.eps_v));
        // q − q_d = ε_p x_p = −e and q̇ − q̇_d = ε_v x_v = −ė.
        let q: Vec<Interval> = d.q.iter().zip(&cell.xp).map(|(&x, &p)| x + ep * p).collect();
        let qd: Vec<Interval> = d.qd.iter().zip(&cell.xv).map(|(&x, &p)| x + ev * p).collect();
        if need[JPOS] {
            out[JPOS] = m.joints.iter().zip(&q).filter_map(|(j, x)| j.position_limit.map(|(lo, hi)| sub_up(x.hi(), hi).max(sub_up(lo, x.lo())))).fold(f64::NEG_INFINITY, f64::max);
        }
        if need[JVEL] {
            out[JVEL] = m.joints.iter().zip(&qd).map(|(j, x)| sub_up(x.mag(), j.velocity_limit)).fold(f64::NEG_INFINITY, f64::max);
        }
        if need[COLL] {
            out[COLL] = self.collision_value(&q, ctx.obstacles);
        }
        if !(need[SEP] || need[SLIP] || need[TIP] || need[TORQ]) {
            return (out, None, None);
        }
        let mut split_scores = None;
        // Auxiliary signals: q̇_a = q̇_d + K_r e, q̈_a = q̈_d + K_r ė.
        // With the same normalised errors, so q̇_a stays correlated with q.
        let kr = Interval::point(tb.gains.k_r);
        let qd_a: Vec<Interval> = d.qd.iter().zip(&cell.xp).map(|(&x, &p)| x - kr * ep * p).collect();
        let qdd_a: Vec<Interval> = d.qdd.iter().zip(&cell.xv).map(|(&x, &p)| x - kr * ev * p).collect();
        let rho_norm = norm_up(&self.mismatch.rho(&q, &qd, &qd_a, &qdd_a));
        if need[TORQ] {
            let radius = add_up(tb.robust_input_bound(rho_norm), mul_up(2.0, ROUNDING_ALLOWANCE));
            let tau = rnea(&Intervals, m, &self.params_nominal, &RneaInput { q: &q, qd: &qd, qd_aux: Some(&qd_a), qdd: &qdd_a, gravity: true }).tau;
            out[TORQ] = m.joints.iter().zip(&tau).map(|(j, t)| sub_up(add_up(t.mag(), radius), j.torque_limit)).fold(f64::NEG_INFINITY, f64::max);
        }
        let c_norm = if (need[SEP] || need[SLIP] || need[TIP]) && m.has_object() { coriolis_norm_bound(m, &q, &qd) } else { f64::INFINITY };
        let a = tb.acceleration_deviation(rho_norm, c_norm);
        let a_ref = cell.a_ref.unwrap_or(a);
        // The cell's acceleration deviations: a_ref x_a, inside ±a. Empty
        // means no executed state lies in this cell: nothing to bound.
        let dev: Option<Vec<Interval>> = if a.is_finite() && a_ref.is_finite() {
            let own = Interval::new(-a, a).expect("a ≥ 0");
            cell.xa.iter().map(|&p| (Interval::point(a_ref) * p).intersection(own)).collect()
        } else {
            None
        };
        if a.is_finite() && a_ref.is_finite() && dev.is_none() {
            for f in [SEP, SLIP, TIP] {
                out[f] = f64::NEG_INFINITY;
            }
        } else if let Some(dev) = dev {
            let qdd: Vec<Interval> = d.qdd.iter().zip(&dev).map(|(&x, &e)| x + e).collect();
            // The errors lie in the cell's boxes and in the 2-balls of radii
            // ε_p, ε_v (‖x_p‖₂, ‖x_v‖₂ ≤ 1) and a (this cell's own bound).
            let balls = self.opts.balls.then(|| ErrorBalls {
                desired: [d.q.clone(), d.qd.clone(), d.qdd.clone()],
                errors: [cell.xp.iter().map(|&p| ep * p).collect(), cell.xv.iter().map(|&p| ev * p).collect(), dev],
                radius: [tb.eps_p, tb.eps_v, a],
            });
            let ([sep, slip, tip], scores) = self.contact_bounds_scored((ctx.mu, ctx.rho, ctx.margin), &q, &qd, &qdd, balls.as_ref(), self.opts.mean_value);
            out[SEP] = sep;
            out[SLIP] = slip;
            out[TIP] = tip;
            // Per cell dimension (x_p, x_v, x_a blocks): the open contact
            // families' terms of that variable, relative to their bounds.
            split_scores = scores.map(|sc| {
                let n = m.dof();
                (0..3 * n)
                    .map(|d| {
                        let var = 3 * (d % n) + d / n;
                        [SEP, SLIP, TIP].iter().zip(&sc).filter(|(f, _)| need[**f]).map(|(f, s)| s[var] / out[*f].abs().max(1e-12)).filter(|x| x.is_finite()).sum()
                    })
                    .collect()
            });
        } else if need[SEP] || need[SLIP] || need[TIP] {
            out[SEP] = f64::INFINITY;
            out[SLIP] = f64::INFINITY;
            out[TIP] = f64::INFINITY;
        }
        for (f, x) in out.iter_mut().enumerate() {
            if need[f] && x.is_nan() {
                *x = f64::INFINITY;
            }
        }
        (out, a.is_finite().then_some(a), split_scores)
    }

    /// Upper bounds of separation `m − f_z`, slip `f_x² + f_y² − μ² f_z²` and
    /// tip `n_x² + n_y² − ρ² f_z²` (`contact = (μ, ρ, m)`) over every state
    /// with `q ∈ Q`, `q̇ ∈ Q̇`, `q̈ ∈ Q̈` and every parameter in the model's
    /// box: what the verifier uses per cell (public for tests and diagnostics).
    ///
    /// Plain (`mean_value = false`): the contact values of the interval
    /// wrench over the box. Otherwise also the smaller of two first-order
    /// forms (proof: `proofs/certificate_verifier.md`, *Mean-value form*):
    ///
    /// - the wrench is affine in `q̈`: `w = w⁰(q, q̇) + A(q) y` with
    ///   `y = q̈ − c` (`c` the centre of `Q̈`), `w⁰ = w(q, q̇, c)`, `A = ∂w/∂q̈`;
    ///   so `h(w) = h(w⁰) + 2 w⁰ᵀ D A y + yᵀ Aᵀ D A y` exactly (`D` the
    ///   diagonal of the quadratic form `h`), bounded with the products
    ///   `y_j y_k` kept per pair;
    /// - `h(w⁰)` over `Q × Q̇` by the mean-value form about the box's float
    ///   midpoint `m`: `h(m) + Σ_i ∂h/∂u_i(U) (U_i − m_i)`, with `h(m)` an
    ///   interval evaluation at the thin point (parameters stay an interval)
    ///   and the derivative enclosures from the [`IntervalDuals`] algebra.
    ///
    /// # Panics
    /// If the model has no object or a joint vector's length is not `dof`.
    pub fn contact_bounds(&self, contact: (f64, f64, f64), q: &[Interval], qd: &[Interval], qdd: &[Interval], mean_value: bool) -> [f64; 3] {
        self.contact_bounds_scored(contact, q, qd, qdd, None, mean_value).0
    }

    /// [`Verifier::contact_bounds`] over the states of the boxes whose errors
    /// also lie in the 2-balls of `balls` (`q = desired + e` per block, and
    /// `q`, `q̇`, `q̈` must contain `desired + errors`): every first-order
    /// term `g·e` is bounded by the smaller of its box form and `r ‖mag g‖₂`
    /// (proof: `proofs/certificate_verifier.md`, *Error balls*).
    ///
    /// # Panics
    /// As [`Verifier::contact_bounds`], or if a block of `balls` does not
    /// have `dof` entries.
    pub fn contact_bounds_balls(&self, contact: (f64, f64, f64), q: &[Interval], qd: &[Interval], qdd: &[Interval], balls: &ErrorBalls, mean_value: bool) -> [f64; 3] {
        self.contact_bounds_scored(contact, q, qd, qdd, Some(balls), mean_value).0
    }

    /// [`Verifier::contact_bounds`] and, for the mean-value form, per family
    /// and variable `3j + k` the size of that variable's terms in the bound
    /// (a bisection heuristic only).
    fn contact_bounds_scored(&self, contact: (f64, f64, f64), q: &[Interval], qd: &[Interval], qdd: &[Interval], balls: Option<&ErrorBalls>, mean_value: bool) -> ([f64; 3], Option<[Vec<f64>; 3]>) {
        let m = self.model;
        let n = m.dof();
        let (mu, rho, margin) = contact;
        let mu2 = Interval::point(mu).sqr();
        let r2 = Interval::point(rho).sqr();
        let margin = Interval::point(margin);
        let plain = |f: &[Interval; 3], mo: &[Interval; 3]| -> [f64; 3] {
            let (fx, fy, fz) = (f[0], f[1], f[2]);
            [(margin - fz).hi(), (fx.sqr() + fy.sqr() - mu2 * fz.sqr()).hi(), (mo[0].sqr() + mo[1].sqr() - r2 * fz.sqr()).hi()]
        };
        let (f_box, mo_box) = object_wrench(&Intervals, m, &self.params_box, &RneaInput { q, qd, qd_aux: None, qdd, gravity: true });
        let mut best = plain(&f_box.0, &mo_box.0);
        let bounded = q.iter().chain(qd).chain(qdd).all(|x| x.is_bounded());
        if !mean_value || 3 * n > MAX_VARS || !bounded {
            return (best, None);
        }
        // Variables u: joint j's q, q̇, q̈ are 3j, 3j + 1, 3j + 2. The dual
        // evaluation runs over Q × Q̇ × {c}; its q̈-partials are A(q) over Q.
        let c: Vec<f64> = qdd.iter().map(|x| x.mid()).collect();
        let y: Vec<Interval> = qdd.iter().zip(&c).map(|(&x, &cj)| x - Interval::point(cj)).collect();
        let mids: Vec<f64> = (0..3 * n).map(|i| if i % 3 == 2 { c[i / 3] } else { [q, qd][i % 3][i / 3].mid() }).collect();
        let offsets: Vec<Interval> = (0..3 * n).map(|i| if i % 3 == 2 { Interval::ZERO } else { [q, qd][i % 3][i / 3] - Interval::point(mids[i]) }).collect();
        let seed = |k: usize| -> Vec<IDual> {
            (0..n).map(|j| IDual::var(if k == 2 { Interval::point(c[j]) } else { [q, qd][k][j] }, 3 * j + k)).collect()
        };
        let (dq, dqd, dqdd) = (seed(0), seed(1), seed(2));
        let (df, dmo) = object_wrench(&IntervalDuals, m, &self.params_box_dual, &RneaInput { q: &dq, qd: &dqd, qd_aux: None, qdd: &dqdd, gravity: true });
        let point = |k: usize| -> Vec<Interval> { (0..n).map(|j| Interval::point(mids[3 * j + k])).collect() };
        let (pq, pqd, pqdd) = (point(0), point(1), point(2));
        let (pf, pmo) = object_wrench(&Intervals, m, &self.params_box, &RneaInput { q: &pq, qd: &pqd, qd_aux: None, qdd: &pqdd, gravity: true });
        if let Some(b) = balls {
            assert!(b.desired.iter().chain(&b.errors).all(|v| v.len() == n), "contact_bounds_balls: every block needs {n} entries");
        }
        // Σ_i g_i (U_i − m_i) over the state variables (q̈ offsets are 0);
        // with error balls also Σ_i g_i (D_i − m_i) + Σ_blocks (g·e), each
        // block's g·e the intersection of its box form and its ball form.
        let spread = |grad: &dyn Fn(usize) -> Interval| -> Interval {
            // Each partial once: the box form and the ball form share them.
            let gs: Vec<Interval> = (0..3 * n).map(|i| if i % 3 == 2 { Interval::ZERO } else { grad(i) }).collect();
            let boxed = (0..3 * n).filter(|i| i % 3 != 2).fold(Interval::ZERO, |acc, i| acc + gs[i] * offsets[i]);
            let Some(b) = balls else { return boxed };
            let mut split = Interval::ZERO;
            for blk in 0..2 {
                let g: Vec<Interval> = (0..n).map(|j| gs[3 * j + blk]).collect();
                let centre = (0..n).fold(Interval::ZERO, |acc, j| acc + g[j] * (b.desired[blk][j] - Interval::point(mids[3 * j + blk])));
                let e_box = (0..n).fold(Interval::ZERO, |acc, j| acc + g[j] * b.errors[blk][j]);
                let e = e_box.intersection(ball_dot(&g, b.radius[blk])).unwrap_or(e_box);
                split = split + centre + e;
            }
            boxed.intersection(split).unwrap_or(boxed)
        };
        // w⁰ over Q × Q̇: (w(m) + J(U)(U − m)) ∩ w⁰(U), per component
        // (fx, fy, fz, nx, ny, nz).
        let duals: [&IDual; 6] = [&df[0], &df[1], &df[2], &dmo[0], &dmo[1], &dmo[2]];
        let at_m: [Interval; 6] = [pf.0[0], pf.0[1], pf.0[2], pmo.0[0], pmo.0[1], pmo.0[2]];
        // J(U)(U − m) per component: used for w⁰ and again for δ below.
        let first_order: [Interval; 6] = std::array::from_fn(|k| spread(&|i| duals[k].partial(i)));
        let w0: [Interval; 6] = std::array::from_fn(|k| {
            let v = duals[k].value();
            (at_m[k] + first_order[k]).intersection(v).unwrap_or(v)
        });
        let two = Interval::point(2.0);
        // One quadratic value a² + b² − κ c² (components a, b, c of the
        // wrench): its bound over the whole box.
        let quadratic = |ia: usize, ib: usize, kappa: Interval, ic: usize| -> (f64, Vec<f64>) {
            let h_m = at_m[ia].sqr() + at_m[ib].sqr() - kappa * at_m[ic].sqr();
            // h(w⁰) over Q × Q̇: the plain form of the tightened w⁰, the
            // mean-value form with ∇h = 2a∇a + 2b∇b − 2κc∇c (a, b, c over
            // the box), and the same expanded about m (δ = w⁰ − w(m)):
            // h(m) + Σ (2a(m)∂a + 2b(m)∂b − 2κc(m)∂c)(U − m) + δ_a² + δ_b² − κδ_c².
            let plain0 = w0[ia].sqr() + w0[ib].sqr() - kappa * w0[ic].sqr();
            let grad = |wa: Interval, wb: Interval, wc: Interval, i: usize| two * (wa * duals[ia].partial(i) + wb * duals[ib].partial(i) - kappa * (wc * duals[ic].partial(i)));
            // ∇h(U)_i (U_i − m_i) per state variable (zero for the q̈ ones):
            // summed for the mean-value form, their sizes steer bisection.
            let mvf_terms: Vec<Interval> = (0..3 * n).map(|i| if i % 3 == 2 { Interval::ZERO } else { grad(w0[ia], w0[ib], w0[ic], i) * offsets[i] }).collect();
            let mvf = h_m + spread(&|i| grad(w0[ia], w0[ib], w0[ic], i));
            let delta = |k: usize| {
                let d = w0[k] - at_m[k];
                d.intersection(first_order[k]).unwrap_or(d)
            };
            let expanded = h_m + spread(&|i| grad(at_m[ia], at_m[ib], at_m[ic], i)) + delta(ia).sqr() + delta(ib).sqr() - kappa * delta(ic).sqr();
            let h0 = plain0.hi().min(mvf.hi()).min(expanded.hi());
            // The q̈ part: Σ_j L_j y_j + Σ_j M_jj y_j² + Σ_{j<k} 2 M_jk y_j y_k,
            // L_j = 2(a⁰ A_aj + b⁰ A_bj − κ c⁰ A_cj), M_jk = A_aj A_ak + A_bj A_bk − κ A_cj A_ck.
            let a_col = |k: usize, j: usize| duals[k].partial(3 * j + 2);
            let mut acc = Interval::ZERO;
            let mut score: Vec<f64> = (0..3 * n).map(|i| if i % 3 == 2 { 0.0 } else { mvf_terms[i].mag() }).collect();
            let l: Vec<Interval> = (0..n).map(|j| two * (w0[ia] * a_col(ia, j) + w0[ib] * a_col(ib, j) - kappa * (w0[ic] * a_col(ic, j)))).collect();
            let mjk: Vec<Vec<Interval>> = (0..n).map(|j| (0..n).map(|k| a_col(ia, j) * a_col(ia, k) + a_col(ib, j) * a_col(ib, k) - kappa * (a_col(ic, j) * a_col(ic, k))).collect()).collect();
            // The (j, k) term of Σ_j M_jj z_j² + Σ_{j<k} 2 M_jk z_j z_k over a box z.
            let pair = |j: usize, k: usize, z: &[Interval]| if k == j { mjk[j][j] * z[j].sqr() } else { two * mjk[j][k] * (z[j] * z[k]) };
            // Σ_j L_j z_j plus the pairs.
            let pairwise = |z: &[Interval]| -> Interval {
                let mut acc = Interval::ZERO;
                for j in 0..n {
                    acc = acc + l[j] * z[j];
                    for k in j..n {
                        acc = acc + pair(j, k, z);
                    }
                }
                acc
            };
            for j in 0..n {
                acc = acc + l[j] * y[j];
                score[3 * j + 2] += (l[j] * y[j]).mag();
                for k in j..n {
                    let t = pair(j, k, &y);
                    acc = acc + t;
                    score[3 * j + 2] += 0.5 * t.mag();
                    score[3 * k + 2] += 0.5 * t.mag();
                }
            }
            let mut top = acc.hi();
            if let Some(b) = balls {
                // y = u + δ, u = q̈_d − c over its box, δ in the error box and
                // the a-ball: Q(u + δ) = Q(u) + (L + 2Mu)·δ + δᵀMδ.
                let u: Vec<Interval> = (0..n).map(|j| b.desired[2][j] - Interval::point(c[j])).collect();
                let lp: Vec<Interval> = (0..n).map(|j| (0..n).fold(l[j], |acc, k| acc + two * mjk[j][k] * u[k])).collect();
                let lin_box = (0..n).fold(Interval::ZERO, |acc, j| acc + lp[j] * b.errors[2][j]);
                let lin = lin_box.hi().min(ball_dot(&lp, b.radius[2]).hi());
                // δᵀMδ over the error box, products kept per pair.
                let quad_only = (0..n).flat_map(|j| (j..n).map(move |k| (j, k))).fold(Interval::ZERO, |acc, (j, k)| acc + pair(j, k, &b.errors[2])).hi();
                let quad = quad_only.min(mul_up(lambda_max_up(&mjk), mul_up(b.radius[2], b.radius[2])));
                let split = add_up(add_up(pairwise(&u).hi(), lin), quad);
                top = top.min(split);
            }
            (add_up(h0, top), score)
        };
        let sep = {
            let az: Vec<Interval> = (0..n).map(|j| duals[2].partial(3 * j + 2)).collect();
            let boxed = (0..n).fold(Interval::ZERO, |acc, j| acc + az[j] * y[j]);
            let lin = match balls {
                Some(b) => {
                    let centre = (0..n).fold(Interval::ZERO, |acc, j| acc + az[j] * (b.desired[2][j] - Interval::point(c[j])));
                    let e_box = (0..n).fold(Interval::ZERO, |acc, j| acc + az[j] * b.errors[2][j]);
                    let e = e_box.intersection(ball_dot(&az, b.radius[2])).unwrap_or(e_box);
                    boxed.intersection(centre + e).unwrap_or(boxed)
                }
                None => boxed,
            };
            (margin - (w0[2] + lin)).hi()
        };
        let sep_score: Vec<f64> = (0..3 * n).map(|i| if i % 3 == 2 { (duals[2].partial(i) * y[i / 3]).mag() } else { (duals[2].partial(i) * offsets[i]).mag() }).collect();
        let ((slip, slip_score), (tip, tip_score)) = (quadratic(0, 1, mu2, 2), quadratic(3, 4, r2, 2));
        for (b, x) in best.iter_mut().zip([sep, slip, tip]) {
            if !x.is_nan() {
                *b = b.min(x);
            }
        }
        (best, Some([sep_score, slip_score, tip_score]))
    }

    /// `−min over (box, obstacle) of max over axes of the separation's lower
    /// bound`: negative iff every pair is proved apart for every joint
    /// position in `q`. `+∞` when a box cannot be placed; `−∞` without obstacles.
    fn collision_value(&self, q: &[Interval], obstacles: &[BoxObstacle]) -> f64 {
        self.collision_value_with(q, obstacles, true)
    }

    /// [`Verifier::collision_value`] with the interval axes only (`exact_axes`
    /// off), as the verifier had it before: kept for the test that compares.
    #[cfg(test)]
    fn collision_value_interval_axes(&self, q: &[Interval], obstacles: &[BoxObstacle]) -> f64 {
        self.collision_value_with(q, obstacles, false)
    }

    fn collision_value_with(&self, q: &[Interval], obstacles: &[BoxObstacle], exact_axes: bool) -> f64 {
        if obstacles.is_empty() {
            return f64::NEG_INFINITY;
        }
        let frames = interval_frames(self.model, q);
        let mut worst = f64::INFINITY;
        for (b, fi) in self.model.collision_boxes.iter().zip(&self.box_frames) {
            let Some(fi) = fi else { return f64::INFINITY };
            let (p, r) = &frames[*fi];
            let centre = *p + r.mul_vec(IVec3::from_f64(b.center));
            let axes: [IVec3; 3] = std::array::from_fn(|k| IVec3([r.0[0][k], r.0[1][k], r.0[2][k]]));
            let gens: [IVec3; 3] = std::array::from_fn(|k| axes[k].scale(Interval::point(b.half_extents[k])));
            // The same axes at the box's midpoint rotation, as exact vectors:
            // a fixed axis keeps the rotation's spread out of `L·(c_b − c_a)`,
            // where it would be multiplied by the distance between the centres.
            let mid_axes: [Vec3; 3] = std::array::from_fn(|k| axes[k].0.map(|x| x.mid()));
            for o in obstacles {
                let o_cols: [Vec3; 3] = std::array::from_fn(|k| [o.rotation[0][k], o.rotation[1][k], o.rotation[2][k]]);
                let o_axes: [IVec3; 3] = o_cols.map(IVec3::from_f64);
                let o_gens: [IVec3; 3] = std::array::from_fn(|k| o_axes[k].scale(Interval::point(o.half_extents[k])));
                let dvec = IVec3::from_f64(o.center) - centre;
                let mut cand: Vec<IVec3> = axes.iter().chain(&o_axes).copied().collect();
                for a in &axes {
                    for ob in &o_axes {
                        cand.push(a.cross(*ob));
                    }
                }
                if exact_axes {
                    cand.extend(point_axes(&mid_axes, &o_cols).iter().map(|l| IVec3::from_f64(*l)));
                }
                let best = cand
                    .iter()
                    .map(|l| {
                        let ra = gens.iter().fold(Interval::ZERO, |acc, g| acc + l.dot(*g).abs());
                        let rb = o_gens.iter().fold(Interval::ZERO, |acc, g| acc + l.dot(*g).abs());
                        (l.dot(dvec).abs() - ra - rb).lo()
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                worst = worst.min(best);
            }
        }
        if worst.is_nan() {
            f64::INFINITY
        } else {
            -worst
        }
    }

    /// Float samples of every family over interval `i`: per family the
    /// largest value, the size of its terms (for the tolerance) and the time.
    fn sample_interval(&self, ctx: &PlanCtx<'_>, i: usize) -> [(f64, f64, f64); NF] {
        let m = self.model;
        let n = m.dof();
        let tb = &ctx.tb;
        let plan = &ctx.plan;
        let nt = ctx.nt;
        let mut best = [(f64::NEG_INFINITY, 0.0, 0.0); NF];
        let mut keep = |f: usize, v: f64, scale: f64, t: f64| {
            // A NaN sample (overflowing inputs) shows nothing either way.
            if !v.is_nan() && (v > best[f].0 || best[f].0 == f64::NEG_INFINITY) {
                best[f] = (v, scale, t);
            }
        };
        // Points of the claim's domain: the tracking errors at zero and at
        // two points of the spheres ‖e‖₂ = ε_p, ‖ė‖₂ = ε_v (the directions of
        // two box vertices, scaled by 1/√n: the claim covers the 2-balls, not
        // the box corners); the acceleration deviation of norm K_r ε_v, which
        // every sound acceleration bound a_i exceeds.
        let unit = 1.0 / (n as f64).sqrt();
        let a_s = tb.gains.k_r * tb.eps_v * unit;
        let patterns: [fn(usize) -> f64; 3] = [|_| 0.0, |_| 1.0, |j| if j % 2 == 0 { 1.0 } else { -1.0 }];
        for frac in [0.0, 0.5, 1.0] {
            let t = (i as f64 + frac) * plan.t_f / nt as f64;
            let (qd_d, qdd_d_v, qddd) = plan.eval(t);
            for (pi, pat) in patterns.iter().enumerate() {
                for sign in [1.0, -1.0] {
                    if pi == 0 && sign < 0.0 {
                        continue;
                    }
                    let e: Vec<f64> = (0..n).map(|j| sign * pat(j) * tb.eps_p * unit).collect();
                    let ed: Vec<f64> = (0..n).map(|j| -sign * pat(j) * tb.eps_v * unit).collect();
                    let q: Vec<f64> = (0..n).map(|j| qd_d[j] - e[j]).collect();
                    let qd: Vec<f64> = (0..n).map(|j| qdd_d_v[j] - ed[j]).collect();
                    let qdd: Vec<f64> = (0..n).map(|j| qddd[j] + sign * pat(j) * a_s).collect();
                    // Joint limits: joint j's value depends on its own error
                    // only, and the axis point ±ε e_j lies on the sphere.
                    for (j, jt) in m.joints.iter().enumerate() {
                        let (qj, qdj) = (qd_d[j] - sign * pat(j) * tb.eps_p, qdd_d_v[j] + sign * pat(j) * tb.eps_v);
                        if let Some((lo, hi)) = jt.position_limit {
                            keep(JPOS, (qj - hi).max(lo - qj), qj.abs() + lo.abs().max(hi.abs()), t);
                        }
                        keep(JVEL, qdj.abs() - jt.velocity_limit, qdj.abs() + jt.velocity_limit, t);
                    }
                    // Input: the nominal torque, pushed outward by the part
                    // of the robust term every input bound allows.
                    let qd_a: Vec<f64> = (0..n).map(|j| qdd_d_v[j] + tb.gains.k_r * e[j]).collect();
                    let qdd_a: Vec<f64> = (0..n).map(|j| qddd[j] + tb.gains.k_r * ed[j]).collect();
                    let tau = rnea(&Float, m, &self.nominal_f, &RneaInput { q: &q, qd: &qd, qd_aux: Some(&qd_a), qdd: &qdd_a, gravity: true }).tau;
                    for (j, jt) in m.joints.iter().enumerate() {
                        let u = tau[j].abs() + tb.robust_extra;
                        keep(TORQ, u - jt.torque_limit, u + jt.torque_limit, t);
                    }
                    if ctx.contact && m.has_object() {
                        for p in &self.samples {
                            let (f, mo) = object_wrench(&Float, m, p, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true });
                            keep(SEP, -f[2] + ctx.margin, f[2].abs() + ctx.margin, t);
                            let (fxy, fz2) = (f[0] * f[0] + f[1] * f[1], ctx.mu * ctx.mu * f[2] * f[2]);
                            keep(SLIP, fxy - fz2, fxy + fz2, t);
                            let (nxy, rz2) = (mo[0] * mo[0] + mo[1] * mo[1], ctx.rho * ctx.rho * f[2] * f[2]);
                            keep(TIP, nxy - rz2, nxy + rz2, t);
                        }
                    }
                    if !ctx.obstacles.is_empty() {
                        keep(COLL, self.sampled_penetration(&q, ctx.obstacles), 1.0, t);
                    }
                }
            }
        }
        best
    }

    /// Largest penetration depth (m) of a collision box into an obstacle at
    /// one configuration (negative: the distance along the best separating
    /// axis), by the separating-axis test with unit axes in floats.
    fn sampled_penetration(&self, q: &[f64], obstacles: &[BoxObstacle]) -> f64 {
        let frames = frame_poses(self.model, q);
        let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let mut worst = f64::NEG_INFINITY;
        for (b, fi) in self.model.collision_boxes.iter().zip(&self.box_frames) {
            let Some(fi) = fi else { continue };
            let (p, r) = (&frames[*fi].p, &frames[*fi].r);
            let rc = crate::spatial::mat_vec(r, &b.center);
            let c = [p[0] + rc[0], p[1] + rc[1], p[2] + rc[2]];
            let axes: [[f64; 3]; 3] = std::array::from_fn(|k| [r[0][k], r[1][k], r[2][k]]);
            for o in obstacles {
                let oa: [[f64; 3]; 3] = std::array::from_fn(|k| [o.rotation[0][k], o.rotation[1][k], o.rotation[2][k]]);
                let d = [o.center[0] - c[0], o.center[1] - c[1], o.center[2] - c[2]];
                let sep = point_axes(&axes, &oa)
                    .iter()
                    .map(|u| {
                        let ra: f64 = (0..3).map(|k| dot(u, &axes[k]).abs() * b.half_extents[k]).sum();
                        let rb: f64 = (0..3).map(|k| dot(u, &oa[k]).abs() * o.half_extents[k]).sum();
                        dot(u, &d).abs() - ra - rb
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                worst = worst.max(-sep);
            }
        }
        worst
    }
}

/// The 15 candidate separating axes of two boxes with axes `a` and `b`
/// (columns), as float unit vectors: the six axes and their nine cross
/// products, less those too short to normalise (parallel pairs). Any fixed
/// vector is a valid candidate, so their rounding costs no soundness. Also
/// the axes of the float test at sampled configurations.
fn point_axes(a: &[Vec3; 3], b: &[Vec3; 3]) -> Vec<Vec3> {
    let unit = |l: Vec3| {
        let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        (len > 1e-9).then(|| l.map(|x| x / len))
    };
    let crosses = a.iter().flat_map(|x| b.iter().map(move |y| cross(x, y)));
    a.iter().chain(b).copied().chain(crosses).filter_map(unit).collect()
}

/// Interval poses `(p, R)` of the base, every body and the object, for every
/// joint position in `q` (the same composition as `dynamics::frame_poses`).
fn interval_frames(model: &Model, q: &[Interval]) -> Vec<(IVec3, IMat3)> {
    let mut out = vec![(IVec3::from_f64([0.0; 3]), IMat3::IDENTITY)];
    let (mut p, mut r) = (IVec3::from_f64([0.0; 3]), IMat3::IDENTITY);
    for (j, joint) in model.joints.iter().enumerate() {
        p = p + r.mul_vec(IVec3::from_f64(joint.origin_translation));
        r = r.mul_mat(IMat3::from_f64(joint.origin_rotation)).mul_mat(Intervals.rotation(joint.axis, &q[j], j));
        out.push((p, r));
    }
    if let Some(o) = &model.object {
        out.push((p + r.mul_vec(IVec3::from_f64(o.translation)), r.mul_mat(IMat3::from_f64(o.rotation))));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(next: &mut impl FnMut() -> u64) -> f64 {
        (next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Over random joint boxes and obstacles placed near the arm: whenever
    /// the interval bound says a box pair is apart (value `< 0`), no sampled
    /// configuration of the box brings a collision box into an obstacle; and
    /// the exact axes prove strictly more than the interval axes alone
    /// (measured against a copy without them).
    #[test]
    fn collision_value_is_sound_and_point_axes_prove_more() {
        let model = crate::model::builtin();
        let v = Verifier::new(&model, 0.1, 10.0, VerifyOptions::default());
        let mut next = crate::test_rng::xorshift64(29);
        let (mut proved, mut proved_interval_axes_only, mut samples) = (0, 0, 0);
        for case in 0..600 {
            let q0: Vec<f64> = (0..7).map(|_| 4.0 * uniform(&mut next) - 2.0).collect();
            let width = [1e-3, 5e-3, 2e-2][case % 3];
            let q: Vec<Interval> = q0.iter().map(|&x| Interval::new(x - width, x + width).unwrap()).collect();
            // An obstacle near a random collision box.
            let frames = frame_poses(&model, &q0);
            let bi = (next() % model.collision_boxes.len() as u64) as usize;
            let b = &model.collision_boxes[bi];
            let Some(fi) = v.box_frames[bi] else { continue };
            let c = crate::spatial::mat_vec(&frames[fi].r, &b.center);
            let dir: Vec3 = std::array::from_fn(|_| uniform(&mut next) - 0.5);
            let len = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
            // Between half and twice the distance at which the two could touch.
            let reach = (b.half_extents.iter().map(|h| h * h).sum::<f64>()).sqrt() + 0.035;
            let distance = reach * (0.5 + 1.5 * uniform(&mut next));
            let centre: Vec3 = std::array::from_fn(|k| frames[fi].p[k] + c[k] + dir[k] / len * distance);
            let obstacle = BoxObstacle::axis_aligned(centre, [0.02, 0.02, 0.02]);
            let value = v.collision_value(&q, std::slice::from_ref(&obstacle));
            if value < 0.0 {
                proved += 1;
                for _ in 0..40 {
                    let qs: Vec<f64> = q.iter().map(|x| x.lo() + (x.hi() - x.lo()) * uniform(&mut next)).collect();
                    assert!(v.sampled_penetration(&qs, std::slice::from_ref(&obstacle)) < 0.0, "case {case}: bound {value} but a sample collides");
                    samples += 1;
                }
            }
            if v.collision_value_interval_axes(&q, std::slice::from_ref(&obstacle)) < 0.0 {
                proved_interval_axes_only += 1;
                assert!(value < 0.0, "case {case}: the exact axes lost a proof");
            }
        }
        assert!(samples >= 2000, "only {samples} samples checked");
        assert!(proved > proved_interval_axes_only, "point axes proved {proved}, interval axes alone {proved_interval_axes_only}");
    }
}
