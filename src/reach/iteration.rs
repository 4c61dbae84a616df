//! One planning iteration's reachable sets (WAITR Alg. 1 with the executed-
//! motion correction of MATH §5a), for every time interval in parallel:
//!
//! - joint states with tracking error (Lemma 7): `q = q_d ⊕ ε_p x_ep`,
//!   `q̇ = q̇_d ⊕ ε_v x_ev`, and the executed acceleration
//!   `q̈ = q̈_d ⊕ a_i x_ea` with `a_i` the acceleration-deviation bound over
//!   the interval (from `ρ̄_i`, the mismatch bound over the interval's state
//!   box, and `c̄_i ≥ ‖C‖` there);
//! - the contact wrench: the ordinary PZ-RNEA of those states with interval
//!   inertial parameters (the object feels the executed motion), computed
//!   once per group of `wrench_split` intervals over their union and
//!   restricted in time to each (`Pz::restrict`), or, for the planner
//!   ([`reach_iteration_coarse_first`]), first per larger group and again
//!   per `wrench_split` only where the coarse sets do not settle the
//!   contact constraints; skipped when not asked for (the ARMOUR baseline);
//! - the swept collision boxes: one pose chain per group of
//!   `occupancy_split` intervals over their union, restricted in time to
//!   each, with the joint rotations formed on their own (per interval with
//!   `occupancy_split = 1`, from the wrench's PZ-RNEA when there is one);
//! - the nominal input: the passivity PZ-RNEA with `q̇_a = q̇_d ⊕ K_r ε_p x_ep`,
//!   `q̈_a = q̈_d ⊕ K_r ε_v x_ev` at nominal parameters, or (the default,
//!   `input_by_intervals`, measured 3× cheaper and about 25 % wider) the
//!   interval RNEA over the interval's box of `(q, q̇, q̇_a, q̈_a)`, which
//!   encloses the same set for all `k` at once, falling back to the PZ-RNEA
//!   when the interval bound comes close to a limit (`input_pz_above`); the
//!   PZ-RNEA is computed per group of `input_split` intervals and restricted
//!   in time to each, like the wrench; the applied input lies within
//!   `input_radius` of it on every joint.
//!
//! Proof: `proofs/reach_wrench.md`.

use crate::constraints::BoxObstacle;
use crate::control::{MismatchBound, TrackingBounds};
use crate::dynamics::{object_wrench_and_rotations, rnea, RneaInput};
use crate::error::{Error, Result};
use crate::interval::round::{add_up, mul_up, sqrt_up};
use crate::interval::Interval;
use crate::model::Model;
use crate::pz::{IndetId, Pz, ReduceOptions, TaylorOptions};
use crate::spatial::{Algebra, Pzs};
use crate::trajectory::{enclose_interval, enclose_span, enclose_span_positions, span_times, DesiredState, PlanSettings, TrajectoryEnclosure};
use rayon::prelude::*;

/// Settings of the reachable-set computation.
#[derive(Clone, Debug)]
pub struct ReachSettings {
    pub plan: PlanSettings,
    /// Degree of the Taylor enclosures of sin and cos.
    pub taylor_degree: u32,
    /// Reduction applied after every product.
    pub reduce: ReduceOptions,
    /// Relative cutoff of monomial pairs inside products (see `pz::product_with_cutoff`).
    pub cutoff: f64,
    /// Include the tracking error (off: the desired motion only).
    pub tracking: bool,
    /// The contact wrench is computed once per group of this many consecutive
    /// intervals, over their union, and restricted in time to each of them
    /// (`Pz::restrict`); 1 computes it per interval.
    pub wrench_split: usize,
    /// Compute the contact-wrench sets (off for the ARMOUR baseline, which
    /// has no contact constraints: the joint rotations the occupancy needs
    /// are then formed on their own, with the same floats).
    pub wrench: bool,
    /// Also compute the nominal input enclosure (for torque limits).
    pub input: bool,
    /// Reduction inside the nominal-input PZ-RNEA (torque limits are rarely
    /// tight, so a smaller cap than the wrench's buys speed).
    pub input_reduce: ReduceOptions,
    /// Enclose the nominal input by the interval RNEA over the interval's
    /// state box (for all `k` at once: no `k` dependence, much cheaper)
    /// instead of the PZ-RNEA.
    pub input_by_intervals: bool,
    /// With `input_by_intervals`: the PZ-RNEA replaces the interval bound in
    /// an interval where, on some joint, the interval bound plus
    /// `input_radius` exceeds this fraction of the torque limit. Below it,
    /// that joint's torque row is below its limit for every `k`: a tighter
    /// row could admit no more plans, so only a fraction close to 1 (but
    /// leaving more room than the planner's `solver_margin`) is worth it.
    pub input_pz_above: f64,
    /// Where the PZ-RNEA of the nominal input is needed, it is computed once
    /// per group of this many consecutive intervals, over their union, and
    /// restricted in time to each interval that needs it (as the wrench is
    /// by `wrench_split`); 1 computes it per interval.
    pub input_split: usize,
    /// Also compute the forward occupancy of every collision box, keeping at
    /// most this many generators per box (0: skip).
    pub occupancy_generators: usize,
    /// Reduction along the occupancy's pose chain, set apart from the
    /// wrench's (a smaller cap is faster and sweeps larger volumes).
    pub occupancy_reduce: ReduceOptions,
    /// The occupancy's pose chain is formed once per group of this many
    /// consecutive intervals, over their union, and restricted in time to
    /// each (`reach::occupancy_of_group`); 1 forms it per interval.
    pub occupancy_split: usize,
}

impl ReachSettings {
    pub fn for_model(model: &Model) -> Self {
        ReachSettings {
            plan: PlanSettings::for_joints(model.dof()),
            taylor_degree: 2,
            reduce: ReduceOptions { threshold: 1e-6, max_monomials: 200, ..ReduceOptions::default() },
            // 1e-4 against 1e-5: 15 % fewer instructions for the wrench sets
            // and 21 % for the occupancy, for force hulls 0.3 % wider at most
            // (reports/bench/reach.md); cap 150 at 1e-5 costs more and is looser.
            cutoff: 1e-4,
            tracking: true,
            // Split 4 against 2 (examples/time_split.rs, reports/bench/reach.md
            // and planner.md, fifteenth session): WAITR's planning iterations
            // 9-10 % shorter in the experiment, force enclosures 1.3-2.7 %
            // wider (split 2 against 1: 0.55-0.7 of the time, 0.7-1.4 % wider).
            wrench_split: 4,
            wrench: true,
            input: true,
            input_reduce: ReduceOptions { threshold: 1e-6, max_monomials: 48, ..ReduceOptions::default() },
            input_by_intervals: true,
            // 0.99 against 0.9: in the straight-line planner's stuck trials
            // the arm holds poses near a torque limit, and the PZ-RNEA of
            // every interval between 0.9 and 0.99 took more time than the
            // wrench sets (reports/bench/reach.md).
            input_pz_above: 0.99,
            // 4 against 1, in the stuck trials' poses: 0.35 of the time, the
            // torque enclosures 2-3 % wider (reports/bench/reach.md).
            input_split: 4,
            occupancy_generators: 12,
            // Cap 100 would take 0.90–0.92 of the occupancy's time for
            // generator sums only 0.02–0.08 % larger, but in the experiment
            // it lost 12 goals and gained 2 (a brake in trial 42 missed its
            // certificate by 0.42 mm; twenty-fourth session,
            // reports/bench/reach.md). Cap 64: about 45 % less time, 1.4 mm
            // more generators per box; the certified brakes missed
            // obstacles by 0.04–0.45 mm.
            occupancy_reduce: ReduceOptions { threshold: 1e-6, max_monomials: 200, ..ReduceOptions::default() },
            // 4 against 1, on 25 planning starts of the benchmark worlds: 0.58
            // of the occupancy's time, the swept boxes' generators 0.17 %
            // larger in sum (8: 0.52 and 0.36 %; reports/bench/reach.md).
            occupancy_split: 4,
        }
    }
}

/// Force and moment the tray exerts on the object (contact frame, moment
/// about the contact-frame origin).
#[derive(Clone, Debug)]
pub struct ContactWrench {
    pub force: Pz<3>,
    pub moment: Pz<3>,
}

/// Reachable sets over one time interval.
#[derive(Clone, Debug)]
pub struct IntervalReach {
    pub index: usize,
    pub t: Interval,
    /// The contact wrench (`None` if not requested: `ReachSettings::wrench`).
    pub wrench: Option<ContactWrench>,
    /// Nominal input per joint (`None` if not requested).
    pub input: Option<Vec<Pz<1>>>,
    /// `|u_j − τ_nom,j| ≤ input_radius` for the applied input.
    pub input_radius: f64,
    /// `ρ̄ ≥ ‖ρ‖` and `c̄ ≥ ‖C‖_F ≥ ‖C‖₂` over the interval's states.
    pub rho_norm: f64,
    pub c_norm: f64,
    /// Bound on `|q̈_j − q̈_d,j|` used for the wrench (its group's when
    /// `wrench_split > 1`, which covers this interval's states too).
    pub accel_dev: f64,
    /// Swept volume of every collision box (empty if not requested).
    pub occupancy: Vec<super::Occupancy>,
    /// Joint-state enclosures (with tracking error).
    pub q: Vec<Pz<1>>,
    pub qd: Vec<Pz<1>>,
}

impl IntervalReach {
    /// The contact-wrench sets.
    ///
    /// # Panics
    /// If they were not computed (`ReachSettings::wrench` off): a caller that
    /// needs them asks for them.
    #[track_caller]
    pub fn wrench(&self) -> &ContactWrench {
        self.wrench.as_ref().expect("reachable sets computed without the contact wrench (ReachSettings::wrench)")
    }
}

/// All intervals of one planning iteration.
#[derive(Clone, Debug)]
pub struct ReachSet {
    pub start: DesiredState,
    pub settings: ReachSettings,
    pub bounds: TrackingBounds,
    pub intervals: Vec<IntervalReach>,
}

/// `a·b·x_id` as a PZ: coefficient `fl(a b)`, its rounding in the remainder.
fn product_term(a: f64, b: f64, id: IndetId) -> Pz<1> {
    let g = a * b;
    let err = crate::interval::round::dot_error_up(mul_up(a.abs(), b.abs()), 1, 1);
    Pz::from_terms([0.0], &[(vec![(id, 1)], [g])], [err]).expect("finite gains")
}

fn hull(p: &Pz<1>) -> Interval {
    p.to_interval()
}

fn norm_up(v: &[f64]) -> f64 {
    sqrt_up(v.iter().fold(0.0, |acc, &x| add_up(acc, mul_up(x, x))))
}

/// An enclosure's joint states with tracking error, their boxes, and the
/// bounds over those boxes that the sets need.
struct States {
    q: Vec<Pz<1>>,
    qd: Vec<Pz<1>>,
    qb: Vec<Interval>,
    qdb: Vec<Interval>,
    qdab: Vec<Interval>,
    qddab: Vec<Interval>,
    rho_norm: f64,
    c_norm: f64,
    accel_dev: f64,
}

/// `(ε_p, ε_v, K_r)`, with the errors zero when tracking is off.
fn tracking_gains(s: &ReachSettings, b: &TrackingBounds) -> (f64, f64, f64) {
    if s.tracking {
        (b.eps_p, b.eps_v, b.gains.k_r)
    } else {
        (0.0, 0.0, b.gains.k_r)
    }
}

/// Lemma 7's `q = q_d ⊕ ε_p x_ep` and `q̇ = q̇_d ⊕ ε_v x_ev`.
fn with_tracking_error(enc: &TrajectoryEnclosure, ep: f64, ev: f64) -> (Vec<Pz<1>>, Vec<Pz<1>>) {
    let qd = enc.qd.iter().enumerate().map(|(j, p)| p.add(&Pz::scalar_linear(0.0, ev, IndetId::tracking_vel(j)))).collect();
    (with_position_error(&enc.q, ep), qd)
}

/// The `q` of [`with_tracking_error`] alone.
fn with_position_error(q_d: &[Pz<1>], ep: f64) -> Vec<Pz<1>> {
    q_d.iter().enumerate().map(|(j, p)| p.add(&Pz::scalar_linear(0.0, ep, IndetId::tracking_pos(j)))).collect()
}

fn states(model: &Model, enc: &TrajectoryEnclosure, s: &ReachSettings, b: &TrackingBounds, mismatch: &MismatchBound) -> States {
    let (ep, ev, kr) = tracking_gains(s, b);
    let (q, qd) = with_tracking_error(enc, ep, ev);
    // Boxes of the states for the mismatch and Coriolis bounds.
    let qb: Vec<Interval> = q.iter().map(hull).collect();
    let qdb: Vec<Interval> = qd.iter().map(hull).collect();
    let widen = |iv: Interval, r: f64| iv + Interval::new(-r, r).unwrap();
    let qdab: Vec<Interval> = enc.qd.iter().map(|p| widen(hull(p), mul_up(kr, ep))).collect();
    let qddab: Vec<Interval> = enc.qdd.iter().map(|p| widen(hull(p), mul_up(kr, ev))).collect();
    let rho_norm = norm_up(&mismatch.rho(&qb, &qdb, &qdab, &qddab));
    let c_norm = crate::control::coriolis_norm_bound(model, &qb, &qdb);
    let accel_dev = if s.tracking { b.acceleration_deviation(rho_norm, c_norm) } else { 0.0 };
    States { q, qd, qb, qdb, qdab, qddab, rho_norm, c_norm, accel_dev }
}

/// The contact wrench over an enclosure (executed acceleration within
/// `accel_dev` of the desired one) and the joint rotations formed on the way.
fn wrench_and_rotations(model: &Model, alg: &Pzs, enc: &TrajectoryEnclosure, st: &States) -> (ContactWrench, Vec<Pz<9>>) {
    let qdd: Vec<Pz<1>> = (0..model.dof()).map(|j| enc.qdd[j].add(&Pz::scalar_linear(0.0, st.accel_dev, IndetId::tracking_acc(j)))).collect();
    let params = model.interval_params(alg);
    let ((force, moment), rotations) = object_wrench_and_rotations(alg, model, &params, &RneaInput { q: &st.q, qd: &st.qd, qd_aux: None, qdd: &qdd, gravity: true });
    (ContactWrench { force, moment }, rotations)
}

/// The rotations `Rot_j(q_j)` of the first `used` joints, as the RNEA's
/// forward pass forms them (the occupancy's pose chain needs no more).
fn joint_rotations(model: &Model, alg: &Pzs, q: &[Pz<1>], used: usize) -> Vec<Pz<9>> {
    model.joints.iter().enumerate().take(used).map(|(j, joint)| alg.rotation(joint.axis, &q[j], j)).collect()
}

/// `Input` unless the start state and the plan settings have one value per joint.
fn check_lengths(model: &Model, start: &DesiredState, settings: &ReachSettings) -> Result<()> {
    let n = model.dof();
    if start.q.len() != n || start.qd.len() != n || start.qdd.len() != n || settings.plan.eta.len() != n {
        return Err(Error::input(format!("desired state must have {n} values per vector")));
    }
    Ok(())
}

fn set_algebra(s: &ReachSettings) -> Pzs {
    let taylor = TaylorOptions { degree: s.taylor_degree, ..TaylorOptions::default() };
    Pzs { sin: taylor, cos: taylor, reduce: Some(s.reduce), cutoff: s.cutoff }
}

/// The range of the time indeterminate of intervals `first..end` (the
/// enclosure's `s = s_mid + s_rad x_t`) that covers interval `j`'s times,
/// rounded outward and clipped to `[-1, 1]`.
fn member_range(plan: &crate::trajectory::PlanSettings, first: usize, end: usize, j: usize) -> (f64, f64) {
    let span = span_times(plan, first, end);
    let (m, r) = (Interval::point(span.mid()), Interval::point(span.rad()));
    let x = |i: usize| (span_times(plan, i, i) - m) / r;
    (x(j).lo().max(-1.0), x(j + 1).hi().min(1.0))
}

/// The contact wrench of intervals `first..end`, computed once over their
/// union and restricted in time to each (with the acceleration bound used,
/// which is the union's).
fn group_wrench(model: &Model, start: &DesiredState, s: &ReachSettings, b: &TrackingBounds, mismatch: &MismatchBound, first: usize, end: usize) -> Vec<(ContactWrench, f64)> {
    let enc = enclose_span(start, &s.plan, first, end);
    let st = states(model, &enc, s, b, mismatch);
    let (w, _) = wrench_and_rotations(model, &set_algebra(s), &enc, &st);
    let t = IndetId::time(first);
    let ranges: Vec<(f64, f64)> = (first..end).map(|j| member_range(&s.plan, first, end, j)).collect();
    let parts = |p: &Pz<3>| p.restrict_many(t, &ranges).expect("sub-ranges of [-1, 1]");
    parts(&w.force).into_iter().zip(parts(&w.moment)).map(|(force, moment)| (ContactWrench { force, moment }, st.accel_dev)).collect()
}

/// Compute one interval's sets (`grouped`: its contact wrench and the
/// acceleration bound it was computed with, when computed for a group of
/// intervals beforehand). Also says whether its input needs the PZ-RNEA,
/// which [`fill_pz_inputs`] then supplies, and which collision boxes come
/// near an obstacle (`None`: all are swept), for [`group_occupancy`] when
/// the occupancy comes per group.
#[allow(clippy::too_many_arguments)]
fn interval_reach(model: &Model, start: &DesiredState, s: &ReachSettings, b: &TrackingBounds, mismatch: &MismatchBound, obstacles: Option<&[BoxObstacle]>, i: usize, grouped: Option<(ContactWrench, f64)>) -> (IntervalReach, bool, Option<Vec<bool>>) {
    let enc = enclose_interval(start, &s.plan, i);
    let st = states(model, &enc, s, b, mismatch);
    let alg = set_algebra(s);
    // Among obstacles, only the boxes that interval kinematics over the
    // state box cannot prove clear of all of them get an occupancy.
    let needed = obstacles.filter(|_| s.occupancy_generators > 0).map(|o| super::boxes_near_obstacles(model, &st.qb, o));
    let (wrench, rnea_rotations, accel_dev) = match grouped {
        Some((w, a)) => (Some(w), None, a),
        None if s.wrench => {
            let (w, r) = wrench_and_rotations(model, &alg, &enc, &st);
            (Some(w), Some(r), st.accel_dev)
        }
        None => (None, None, st.accel_dev),
    };
    // Per interval unless the occupancy comes per group afterwards.
    let occupancy_here = s.occupancy_generators > 0 && s.occupancy_split <= 1;
    let rotations = match rnea_rotations {
        Some(r) => r,
        None if occupancy_here => joint_rotations(model, &alg, &st.q, super::occupancy::rotations_used(model, needed.as_deref())),
        None => Vec::new(),
    };
    let States { q, qd, qb, qdb, qdab, qddab, rho_norm, c_norm, .. } = st;
    // The applied input is fl(τ_nom) + v around the τ_nom the sets enclose;
    // without tracking, only the rounding allowances.
    let input_radius = if s.tracking { b.applied_input_radius(rho_norm) } else { mul_up(2.0, crate::control::ROUNDING_ALLOWANCE) };
    // The PZ-RNEA input, where needed, comes per group afterwards
    // (`input_split`); `None` here marks the need.
    let (input, input_pz_needed) = match (s.input, s.input_by_intervals) {
        (false, _) => (None, false),
        (true, false) => (None, true),
        (true, true) => {
            // τ_nom over the box of (q, q̇, q̇_a, q̈_a): one interval RNEA. If
            // it comes within `input_pz_above` of a torque limit, the tighter
            // PZ-RNEA (correlated with k and the tracking errors) is used instead.
            let nominal = model.nominal_params(&crate::spatial::Intervals);
            let tau = rnea(&crate::spatial::Intervals, model, &nominal, &RneaInput { q: &qb, qd: &qdb, qd_aux: Some(&qdab), qdd: &qddab, gravity: true }).tau;
            let near_limit = tau.iter().zip(&model.joints).any(|(iv, j)| add_up(iv.mag(), input_radius) > s.input_pz_above * j.torque_limit);
            if near_limit {
                (None, true)
            } else {
                (Some(tau.iter().map(|iv| Pz::from_terms([iv.mid()], &[], [iv.rad()]).expect("finite torque bounds")).collect()), false)
            }
        }
    };
    let occupancy = if occupancy_here {
        super::occupancy(model, &Pzs { reduce: Some(s.occupancy_reduce), ..alg }, &rotations, i, s.occupancy_generators, needed.as_deref())
    } else {
        Vec::new()
    };
    (IntervalReach { index: i, t: enc.t, wrench, input, input_radius, rho_norm, c_norm, accel_dev, occupancy, q, qd }, input_pz_needed, needed)
}

/// The occupancy of intervals `first..end` from one pose chain over their
/// union, restricted in time to each (`needed[j]`: the boxes interval `j`
/// needs, `None` for all).
fn group_occupancy(model: &Model, start: &DesiredState, s: &ReachSettings, b: &TrackingBounds, first: usize, end: usize, needed: &[Option<Vec<bool>>]) -> Vec<Vec<super::Occupancy>> {
    // The occupancy needs only the positions.
    let (ep, _, _) = tracking_gains(s, b);
    let q = with_position_error(&enclose_span_positions(start, &s.plan, first, end), ep);
    let alg = set_algebra(s);
    let used = (first..end).map(|j| super::occupancy::rotations_used(model, needed[j].as_deref())).max().unwrap_or(0);
    let rotations = joint_rotations(model, &alg, &q, used);
    let members: Vec<super::GroupMember<'_>> = (first..end)
        .map(|j| {
            let (lo, hi) = if end - first == 1 { (-1.0, 1.0) } else { member_range(&s.plan, first, end, j) };
            super::GroupMember { interval: j, lo, hi, needed: needed[j].as_deref() }
        })
        .collect();
    super::occupancy_of_group(model, &Pzs { reduce: Some(s.occupancy_reduce), ..alg }, &rotations, IndetId::time(first), &members, s.occupancy_generators)
}

/// The nominal input by the passivity PZ-RNEA over intervals `first..end`
/// at once, restricted in time to each interval of `members` (a subset).
fn group_input(model: &Model, start: &DesiredState, s: &ReachSettings, b: &TrackingBounds, first: usize, end: usize, members: &[usize]) -> Vec<Vec<Pz<1>>> {
    let n = model.dof();
    let enc = enclose_span(start, &s.plan, first, end);
    let (ep, ev, kr) = tracking_gains(s, b);
    let (q, qd) = with_tracking_error(&enc, ep, ev);
    // e = q_d − q = −ε_p x_ep and ė = −ε_v x_ev: the same indeterminates,
    // with the sign that keeps them correlated with q and q̇.
    let qd_a: Vec<Pz<1>> = (0..n).map(|j| enc.qd[j].add(&product_term(-kr, ep, IndetId::tracking_pos(j)))).collect();
    let qdd_a: Vec<Pz<1>> = (0..n).map(|j| enc.qdd[j].add(&product_term(-kr, ev, IndetId::tracking_vel(j)))).collect();
    let alg_in = Pzs { reduce: Some(s.input_reduce), ..set_algebra(s) };
    let nominal = model.nominal_params(&alg_in);
    let tau = rnea(&alg_in, model, &nominal, &RneaInput { q: &q, qd: &qd, qd_aux: Some(&qd_a), qdd: &qdd_a, gravity: true }).tau;
    if end - first == 1 {
        // One interval (its only member): its own enclosure, nothing to restrict.
        return vec![tau];
    }
    let t = IndetId::time(first);
    let ranges: Vec<(f64, f64)> = members.iter().map(|&j| member_range(&s.plan, first, end, j)).collect();
    // Per joint, its torque restricted to every member's range; then per member.
    let mut per_joint: Vec<std::vec::IntoIter<Pz<1>>> = tau.iter().map(|p| p.restrict_many(t, &ranges).expect("sub-ranges of [-1, 1]").into_iter()).collect();
    (0..members.len()).map(|_| per_joint.iter_mut().map(|parts| parts.next().expect("one part per member")).collect()).collect()
}

/// Fill in the PZ-RNEA input of every interval that needs it, per group of
/// `input_split` intervals (in parallel over groups).
fn fill_pz_inputs(model: &Model, start: &DesiredState, s: &ReachSettings, b: &TrackingBounds, intervals: &mut [IntervalReach], needed: &[bool]) {
    let split = s.input_split.max(1);
    let n_t = intervals.len();
    let groups: Vec<(usize, usize, Vec<usize>)> = (0..n_t.div_ceil(split))
        .map(|g| (g * split, ((g + 1) * split).min(n_t)))
        .map(|(first, end)| (first, end, (first..end).filter(|&i| needed[i]).collect::<Vec<usize>>()))
        .filter(|(_, _, m)| !m.is_empty())
        .collect();
    let inputs: Vec<Vec<Vec<Pz<1>>>> = groups.par_iter().map(|(first, end, members)| group_input(model, start, s, b, *first, *end, members)).collect();
    for ((_, _, members), parts) in groups.iter().zip(inputs) {
        for (&i, tau) in members.iter().zip(parts) {
            intervals[i].input = Some(tau);
        }
    }
}

/// The reachable sets of one planning iteration from the desired state `start`.
///
/// # Errors
/// `Input` if the model has no object or the state has the wrong length.
pub fn reach_iteration(model: &Model, start: &DesiredState, settings: &ReachSettings, bounds: &TrackingBounds) -> Result<ReachSet> {
    reach_iteration_impl(model, start, settings, bounds, None)
}

/// [`reach_iteration`] for planning among `obstacles`: in each interval, the
/// occupancy covers only the collision boxes that may come near one of them
/// ([`super::boxes_near_obstacles`]); the others are proved clear of every
/// obstacle for all plans in that interval. The sets it does compute are
/// [`reach_iteration`]'s, float for float.
///
/// # Errors
/// As [`reach_iteration`].
pub fn reach_iteration_among(model: &Model, start: &DesiredState, settings: &ReachSettings, bounds: &TrackingBounds, obstacles: &[BoxObstacle]) -> Result<ReachSet> {
    reach_iteration_impl(model, start, settings, bounds, Some(obstacles))
}

/// A coarse first pass over the contact wrench, for a caller that needs the
/// sets of `ReachSettings::wrench_split` only where coarser ones leave its
/// question open ([`reach_iteration_coarse_first`]).
pub struct CoarseFirst<'a> {
    /// Intervals per group of the first pass (more than `wrench_split`).
    pub split: usize,
    /// Whether an interval's sets, with the coarse wrench, already serve
    /// the caller (for the planner: every contact constraint is below its
    /// margin for every `k`, so the optimiser never sees it).
    pub settled: &'a (dyn Fn(&IntervalReach) -> bool + Sync),
}

/// [`reach_iteration_among`] with the contact wrench computed first per
/// group of `coarse.split` intervals, in time order, and again per group of
/// `wrench_split` where the coarse one is not used; those intervals get
/// [`reach_iteration_among`]'s sets float for float.
///
/// The coarse pass stops after the first coarse group in which no group of
/// `wrench_split` is wholly settled (`coarse.settled` accepts every member):
/// such a group saves no fine group, and in practice no later group
/// settles any interval either (the settled intervals come first in the
/// plan; `reports/bench/reach.md`), so the groups after it are not computed
/// coarse at all. Which groups were computed does not depend on the
/// thread count (a wave of groups computed in parallel keeps only those up
/// to the first that stops the pass). Every fine group with a member that
/// is not settled, or that the pass did not reach, is computed again. The
/// settled intervals keep their coarse wrench (sound too, only wider: proof
/// `reach_wrench.md` (f) holds for any group size); every other set is
/// [`reach_iteration_among`]'s. Also says, per interval, whether it kept its
/// coarse wrench.
///
/// # Errors
/// As [`reach_iteration`].
pub fn reach_iteration_coarse_first(model: &Model, start: &DesiredState, settings: &ReachSettings, bounds: &TrackingBounds, obstacles: &[BoxObstacle], coarse: &CoarseFirst<'_>) -> Result<(ReachSet, Vec<bool>)> {
    let split = settings.wrench_split.max(1);
    if !settings.wrench || split == 1 || coarse.split <= split {
        return Ok((reach_iteration_impl(model, start, settings, bounds, Some(obstacles))?, vec![false; settings.plan.n_t]));
    }
    // Every set but the wrench (they do not depend on it), then the wrench.
    let mut sets = reach_iteration_impl(model, start, &ReachSettings { wrench: false, ..settings.clone() }, bounds, Some(obstacles))?;
    sets.settings = settings.clone();
    let n_t = settings.plan.n_t;
    let mismatch = MismatchBound::new(model);
    let coarse_settings = ReachSettings { wrench_split: coarse.split, ..settings.clone() };
    let coarse_groups = n_t.div_ceil(coarse.split);
    let wave = rayon::current_num_threads().max(1);
    let mut settled = vec![false; n_t];
    let mut first = 0;
    'pass: while first < coarse_groups {
        let wave_groups: Vec<usize> = (first..(first + wave).min(coarse_groups)).collect();
        let wrenches: Vec<Vec<(ContactWrench, f64)>> = wave_groups.par_iter().map(|&g| group_wrench(model, start, &coarse_settings, bounds, &mismatch, g * coarse.split, ((g + 1) * coarse.split).min(n_t))).collect();
        for (&g, members) in wave_groups.iter().zip(wrenches) {
            let range = g * coarse.split..((g + 1) * coarse.split).min(n_t);
            for (iv, (w, a)) in sets.intervals[range.clone()].iter_mut().zip(members) {
                iv.wrench = Some(w);
                iv.accel_dev = a;
            }
            let accepted: Vec<bool> = sets.intervals[range.clone()].par_iter().map(|r| (coarse.settled)(r)).collect();
            settled[range.clone()].copy_from_slice(&accepted);
            // A fine group wholly settled by now (one reaching past this
            // group is not: its later members are not computed yet).
            let saves_one = (range.start / split..=(range.end - 1) / split).any(|f| (f * split..((f + 1) * split).min(n_t)).all(|i| settled[i]));
            if !saves_one {
                break 'pass;
            }
        }
        first += wave_groups.len();
    }
    let redo: Vec<usize> = (0..n_t.div_ceil(split)).filter(|g| (g * split..((g + 1) * split).min(n_t)).any(|i| !settled[i])).collect();
    let mut kept = vec![true; n_t];
    let fine: Vec<Vec<(ContactWrench, f64)>> = redo.par_iter().map(|&g| group_wrench(model, start, settings, bounds, &mismatch, g * split, ((g + 1) * split).min(n_t))).collect();
    for (g, members) in redo.iter().zip(fine) {
        for (j, (w, a)) in members.into_iter().enumerate() {
            let iv = &mut sets.intervals[g * split + j];
            iv.wrench = Some(w);
            iv.accel_dev = a;
            kept[g * split + j] = false;
        }
    }
    Ok((sets, kept))
}

fn reach_iteration_impl(model: &Model, start: &DesiredState, settings: &ReachSettings, bounds: &TrackingBounds, obstacles: Option<&[BoxObstacle]>) -> Result<ReachSet> {
    if !model.has_object() {
        return Err(Error::input(format!("{}: the model has no object (reachable contact wrenches need one)", model.source)));
    }
    check_lengths(model, start, settings)?;
    let mismatch = MismatchBound::new(model);
    let n_t = settings.plan.n_t;
    let split = settings.wrench_split.max(1);
    let grouped: Vec<Option<(ContactWrench, f64)>> = if settings.wrench && split > 1 {
        // Each group of `split` intervals (the last may be shorter) at once.
        let groups: Vec<Vec<(ContactWrench, f64)>> = (0..n_t.div_ceil(split)).into_par_iter().map(|g| group_wrench(model, start, settings, bounds, &mismatch, g * split, ((g + 1) * split).min(n_t))).collect();
        groups.into_iter().flatten().map(Some).collect()
    } else {
        (0..n_t).map(|_| None).collect()
    };
    let per_interval: Vec<(IntervalReach, bool, Option<Vec<bool>>)> = grouped.into_par_iter().enumerate().map(|(i, w)| interval_reach(model, start, settings, bounds, &mismatch, obstacles, i, w)).collect();
    let mut intervals = Vec::with_capacity(n_t);
    let (mut pz_input_needed, mut boxes_needed) = (Vec::with_capacity(n_t), Vec::with_capacity(n_t));
    for (r, pz_input, boxes) in per_interval {
        intervals.push(r);
        pz_input_needed.push(pz_input);
        boxes_needed.push(boxes);
    }
    fill_pz_inputs(model, start, settings, bounds, &mut intervals, &pz_input_needed);
    if settings.occupancy_generators > 0 && settings.occupancy_split > 1 {
        for (r, occupancy) in intervals.iter_mut().zip(occupancy_by_groups(model, start, settings, bounds, &boxes_needed)) {
            r.occupancy = occupancy;
        }
    }
    Ok(ReachSet { start: start.clone(), settings: settings.clone(), bounds: *bounds, intervals })
}

/// The occupancy of every interval, per group of `occupancy_split`
/// intervals (in parallel over groups); `needed[i]`: the boxes interval `i`
/// needs (`None`: all).
fn occupancy_by_groups(model: &Model, start: &DesiredState, s: &ReachSettings, b: &TrackingBounds, needed: &[Option<Vec<bool>>]) -> Vec<Vec<super::Occupancy>> {
    let (n_t, split) = (s.plan.n_t, s.occupancy_split.max(1));
    let groups: Vec<Vec<Vec<super::Occupancy>>> = (0..n_t.div_ceil(split)).into_par_iter().map(|g| group_occupancy(model, start, s, b, g * split, ((g + 1) * split).min(n_t), needed)).collect();
    groups.into_iter().flatten().collect()
}

/// The forward occupancy alone (MATH §7): per interval, the swept volume of
/// every collision box for every plan, the tracking error included, among
/// `obstacles` (if given) only of the boxes the screen cannot clear. The
/// same floats as the `occupancy` of [`reach_iteration`] (or
/// [`reach_iteration_among`]) with these settings, without the contact
/// wrench, the input, or the mismatch and Coriolis bounds that those need.
///
/// # Errors
/// `Input` if the start state or the plan settings have the wrong length.
pub fn forward_occupancy(model: &Model, start: &DesiredState, settings: &ReachSettings, bounds: &TrackingBounds, obstacles: Option<&[BoxObstacle]>) -> Result<Vec<Vec<super::Occupancy>>> {
    check_lengths(model, start, settings)?;
    let n_t = settings.plan.n_t;
    if settings.occupancy_generators == 0 {
        return Ok((0..n_t).map(|_| Vec::new()).collect());
    }
    let (ep, _, _) = tracking_gains(settings, bounds);
    // Per interval, the joint positions with their tracking error: for the
    // screen's state box, and, per interval, for the rotations.
    let positions = |i: usize| with_position_error(&enclose_span_positions(start, &settings.plan, i, i + 1), ep);
    let needed: Vec<Option<Vec<bool>>> = (0..n_t).into_par_iter().map(|i| obstacles.map(|o| super::boxes_near_obstacles(model, &positions(i).iter().map(hull).collect::<Vec<_>>(), o))).collect();
    if settings.occupancy_split > 1 {
        return Ok(occupancy_by_groups(model, start, settings, bounds, &needed));
    }
    let alg = set_algebra(settings);
    let chain_alg = Pzs { reduce: Some(settings.occupancy_reduce), ..alg };
    Ok((0..n_t)
        .into_par_iter()
        .map(|i| {
            let rotations = joint_rotations(model, &alg, &positions(i), super::occupancy::rotations_used(model, needed[i].as_deref()));
            super::occupancy(model, &chain_alg, &rotations, i, settings.occupancy_generators, needed[i].as_deref())
        })
        .collect())
}
