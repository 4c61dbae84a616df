//! One planning iteration (WAITR Alg. 2): reachable sets from the desired
//! start state, the constraint polynomials, optimisation within the time
//! limit, the rigorous re-check of the proposed `k`, and the certificate.

use super::problem::{contact_never_active, Objective, PlanningProblem, Rejection};
use super::solver::{OpenSolver, Solver, SolverOutcome};
use crate::certificate::{Certificate, ContactRecord, SolverRecord, StartState, Timings, TrackingRecord, FORMAT};
use crate::constraints::{limit_constraints, BoxObstacle, CollisionSet, ContactConstraint};
use crate::control::TrackingBounds;
use crate::error::Result;
use crate::model::Model;
use crate::reach::{reach_iteration_coarse_first, CoarseFirst, IntervalReach, ReachSet, ReachSettings};
use rayon::prelude::*;
use crate::trajectory::{DesiredState, Plan};
use std::borrow::Cow;
use std::time::{Duration, Instant};

/// WAITR (all constraints) or the ARMOUR baseline (no contact constraints).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Waitr,
    Armour,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Waitr => "waitr",
            Method::Armour => "armour",
        }
    }
}

/// Settings of the planner.
#[derive(Clone, Debug)]
pub struct PlannerSettings {
    pub method: Method,
    pub reach: ReachSettings,
    /// Margin on the normal force of the separation constraint (N).
    pub normal_margin: f64,
    /// Tightening of every constraint inside the optimiser.
    pub solver_margin: f64,
    /// Wall-clock limit of one iteration (reachable sets included); `None`
    /// means `t_p`.
    pub time_limit: Option<Duration>,
    /// WAITR computes the contact wrench first per group of this many
    /// intervals, in time order until a group settles no group of
    /// `reach.wrench_split`, and again per group of `reach.wrench_split`
    /// wherever some interval's contact constraints could still become
    /// active for some `k` or the first pass stopped short
    /// (`reach::reach_iteration_coarse_first`); the optimiser sees the same
    /// constraints, from the same sets. 0 or at most `reach.wrench_split`: off.
    pub coarse_wrench_split: usize,
    /// When neither the solver's proposal nor the warm start is certified
    /// and time is left, run the solver once more from the centre `k = 0`
    /// of the parameter box (skipped when the warm start is the centre).
    /// A warm start in a corner of the feasible set can stall the augmented
    /// Lagrangian; the experiment's 7 braking iterations of `076546e` were
    /// all such stalls, with most of `t_p` left.
    pub restart_from_centre: bool,
}

impl PlannerSettings {
    pub fn for_model(model: &Model, method: Method) -> Self {
        PlannerSettings { method, reach: ReachSettings { wrench: method == Method::Waitr, ..ReachSettings::for_model(model) }, normal_margin: 0.01, solver_margin: 1e-3, time_limit: None, coarse_wrench_split: 16, restart_from_centre: true }
    }
}

/// The result of one iteration.
#[derive(Clone, Debug)]
pub struct IterationOutcome {
    /// The certified plan, or `None` (brake: keep executing the previous plan).
    pub plan: Option<Plan>,
    pub certificate: Certificate,
    /// Why the last candidate was rejected, when braking.
    pub rejection: Option<Rejection>,
}

/// One iteration's reachable sets and contact constraints
/// ([`Planner::reach_and_contact`]).
#[derive(Clone, Debug)]
pub struct ContactSets {
    pub reach: ReachSet,
    /// Per interval (empty for the ARMOUR baseline).
    pub contact: Vec<ContactConstraint>,
    /// Per interval: whether it kept the wrench of the coarse first pass
    /// (`PlannerSettings::coarse_wrench_split`).
    pub coarse_kept: Vec<bool>,
}

/// A planner for one model, world and method.
pub struct Planner<'a> {
    pub model: &'a Model,
    pub bounds: TrackingBounds,
    pub settings: PlannerSettings,
    pub obstacles: Vec<BoxObstacle>,
    pub solver: Box<dyn Solver>,
}

impl<'a> Planner<'a> {
    pub fn new(model: &'a Model, bounds: TrackingBounds, settings: PlannerSettings, obstacles: Vec<BoxObstacle>) -> Self {
        Planner { model, bounds, settings, obstacles, solver: Box::new(OpenSolver::default()) }
    }

    /// The reachable sets of one iteration and WAITR's contact constraints
    /// (none for the ARMOUR baseline), as [`Planner::problem`] forms them.
    ///
    /// # Errors
    /// As [`crate::reach::reach_iteration_among`].
    pub fn reach_and_contact(&self, start: &DesiredState) -> Result<ContactSets> {
        let model = self.model;
        let n = model.dof();
        // The ARMOUR baseline has no contact constraints, so it skips the
        // wrench sets; every set it does use comes out float for float the same.
        let needs_wrench = self.settings.method == Method::Waitr;
        let reach_settings = if self.settings.reach.wrench == needs_wrench {
            Cow::Borrowed(&self.settings.reach)
        } else {
            Cow::Owned(ReachSettings { wrench: needs_wrench, ..self.settings.reach.clone() })
        };
        let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
        // An interval whose coarse contact constraints are below the margin
        // for every k is one the optimiser would not see with finer sets
        // either; its constraint is kept, as it is built from the sets the
        // interval keeps.
        let contact_of = |r: &IntervalReach| ContactConstraint::new(r, n, mu, radius, self.settings.normal_margin);
        let kept: Vec<std::sync::OnceLock<ContactConstraint>> = (0..self.settings.reach.plan.n_t).map(|_| std::sync::OnceLock::new()).collect();
        let settled = |r: &IntervalReach| {
            let c = contact_of(r);
            let never = contact_never_active(&c, self.settings.solver_margin);
            if never {
                // Each interval is tested once.
                let _ = kept[r.index].set(c);
            }
            never
        };
        let coarse = CoarseFirst { split: self.settings.coarse_wrench_split, settled: &settled };
        let (reach, coarse_kept) = reach_iteration_coarse_first(model, start, &reach_settings, &self.bounds, &self.obstacles, &coarse)?;
        // The others are built on their own (in parallel; `collect` keeps
        // the interval order).
        let contact = match self.settings.method {
            Method::Waitr => {
                // Only where the interval kept the coarse wrench it was built from.
                let built: Vec<Option<ContactConstraint>> = kept.into_iter().zip(&coarse_kept).map(|(c, &coarse)| c.into_inner().filter(|_| coarse)).collect();
                reach.intervals.par_iter().zip(built).map(|(r, c)| c.unwrap_or_else(|| contact_of(r))).collect()
            }
            Method::Armour => Vec::new(),
        };
        Ok(ContactSets { reach, contact, coarse_kept })
    }

    /// The optimisation problem of one iteration from the reachable sets.
    ///
    /// # Errors
    /// As [`crate::reach::reach_iteration_among`].
    pub fn problem(&self, start: &DesiredState, waypoint: &[f64]) -> Result<PlanningProblem> {
        let model = self.model;
        let ContactSets { reach, contact, .. } = self.reach_and_contact(start)?;
        let limits = reach.intervals.par_iter().flat_map_iter(|r| limit_constraints(model, r)).collect();
        let collision = CollisionSet::new(reach.intervals.iter().flat_map(|r| r.occupancy.iter()), &self.obstacles);
        let objective = Objective { start: start.clone(), plan: self.settings.reach.plan.clone(), waypoint: waypoint.to_vec(), continuous: model.joints.iter().map(|j| j.position_limit.is_none()).collect() };
        Ok(PlanningProblem::new(objective, contact, limits, collision, self.settings.solver_margin))
    }

    /// Plan from the desired state `start` toward `waypoint`, warm-started at `warm`.
    ///
    /// # Errors
    /// As [`crate::reach::reach_iteration_among`] (bad lengths, no object).
    pub fn plan_iteration(&self, iteration: usize, start: &DesiredState, waypoint: &[f64], warm: &[f64]) -> Result<IterationOutcome> {
        let t0 = Instant::now();
        let limit = self.settings.time_limit.unwrap_or(Duration::from_secs_f64(self.settings.reach.plan.t_p));
        let deadline = t0 + limit;
        let problem = self.problem(start, waypoint)?;
        let t_reach = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let mut outcome = if Instant::now() < deadline {
            self.solver.solve(&problem, warm, deadline)
        } else {
            SolverOutcome { k: warm.to_vec(), status: "timeout".into(), iterations: 0 }
        };
        let mut t_opt = t1.elapsed().as_secs_f64();
        // Acceptance: the rigorous re-check, within the time limit, of the
        // solver's proposal and then of the warm start; failing both, of the
        // proposal of a second run from the centre.
        let mut accepted = None;
        let mut rejection = None;
        let mut restarts = 0;
        if Instant::now() < deadline {
            for cand in [&outcome.k, &warm.to_vec()] {
                match problem.certify(cand) {
                    Ok(bounds) => {
                        accepted = Some((cand.clone(), bounds));
                        break;
                    }
                    Err(r) => rejection = rejection.or(Some(r)),
                }
            }
            if accepted.is_none() && self.settings.restart_from_centre && warm.iter().any(|&x| x != 0.0) && Instant::now() < deadline {
                let t2 = Instant::now();
                let again = self.solver.solve(&problem, &vec![0.0; warm.len()], deadline);
                t_opt += t2.elapsed().as_secs_f64();
                restarts = 1;
                outcome = SolverOutcome { iterations: outcome.iterations + again.iterations, ..again };
                if Instant::now() < deadline {
                    match problem.certify(&outcome.k) {
                        Ok(bounds) => accepted = Some((outcome.k.clone(), bounds)),
                        Err(r) => rejection = Some(r),
                    }
                }
            }
            if Instant::now() >= deadline {
                accepted = None; // found too late: the robot has already committed to braking
            }
        }
        let total = t0.elapsed().as_secs_f64();
        let b = &self.bounds;
        let plan_settings = &self.settings.reach.plan;
        let (k, intervals, decision) = match &accepted {
            Some((k, bounds)) => (Some(k.clone()), bounds.clone(), "plan"),
            None => (None, Vec::new(), "brake"),
        };
        let certificate = Certificate {
            format: FORMAT.into(),
            iteration,
            method: self.settings.method.name().into(),
            model: self.model.source.clone(),
            model_digest: self.model.digest(),
            planning_digest: self.model.planning_digest(),
            start: StartState { q: start.q.clone(), qd: start.qd.clone(), qdd: start.qdd.clone() },
            k,
            decision: decision.into(),
            t_p: plan_settings.t_p,
            t_f: plan_settings.t_f,
            n_t: plan_settings.n_t,
            eta: plan_settings.eta.clone(),
            tracking: TrackingRecord { k_r: b.gains.k_r, v_m: b.gains.v_m, alpha: b.gains.alpha, sigma_m: b.sigma_m, sigma_max: b.sigma_max, eps: b.eps, eps_p: b.eps_p, eps_v: b.eps_v },
            contact: ContactRecord { mu_s: self.model.contact.mu_s.lo(), patch_radius: self.model.contact.patch_radius.lo(), normal_margin: self.settings.normal_margin },
            obstacles: self.obstacles.clone(),
            intervals,
            solver: SolverRecord { name: self.solver.name().into(), status: outcome.status.clone(), iterations: outcome.iterations, restarts },
            timings: Timings { reach: t_reach, optimise: t_opt, total },
            digest: String::new(),
        }
        .seal();
        let plan = accepted.map(|(k, _)| Plan::new(start.clone(), k, plan_settings));
        Ok(IterationOutcome { plan, certificate, rejection: if decision == "brake" { rejection } else { None } })
    }
}
