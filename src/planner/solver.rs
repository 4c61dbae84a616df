//! Solvers for [`PlanningProblem`], behind one small trait so another backend
//! can be added. A solver only proposes a `k`; acceptance is decided by
//! `PlanningProblem::certify`, never by the solver's own status.
//!
//! The default backend is `optimization_engine` (OpEn): an augmented
//! Lagrangian over `F₁(k) = h(k) ∈ (−∞, 0]^m` with PANOC inner solves on the
//! box `[−1, 1]^n`.

use super::problem::PlanningProblem;
use optimization_engine::alm::{AlmCache, AlmFactory, AlmOptimizer, AlmProblem, NO_MAPPING};
use optimization_engine::constraints::Rectangle;
use optimization_engine::core::ExitStatus;
use optimization_engine::panoc::PANOCCache;
use std::cell::RefCell;
use std::time::Instant;

/// What a solver reports.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOutcome {
    pub k: Vec<f64>,
    /// `converged`, `iterations`, `timeout` or `error: …` (informational only).
    pub status: String,
    pub iterations: usize,
}

/// A trajectory optimiser.
pub trait Solver: Send + Sync {
    fn name(&self) -> &'static str;
    /// Propose a `k ∈ [−1, 1]^n` from the warm start `k0`, returning by `deadline`.
    fn solve(&self, problem: &PlanningProblem, k0: &[f64], deadline: Instant) -> SolverOutcome;
}

/// Settings of the OpEn backend (deterministic iteration budgets; the
/// deadline is a cap that only a pathological iteration should reach).
#[derive(Clone, Debug)]
pub struct OpenSolver {
    pub tolerance: f64,
    pub max_outer_iterations: usize,
    pub max_inner_iterations: usize,
    pub initial_penalty: f64,
    pub lbfgs_memory: usize,
}

impl Default for OpenSolver {
    /// Measured on the experiment's worlds (`reports/bench/planner.md`,
    /// 2026-12-24): against a tolerance of `10⁻⁵` and an initial penalty of
    /// 10, these take a fifth of the solver iterations where the
    /// straight-line waypoint is out of reach, for the same goals. A
    /// proposal is only a candidate: `certify` decides.
    fn default() -> Self {
        OpenSolver { tolerance: 1e-4, max_outer_iterations: 12, max_inner_iterations: 300, initial_penalty: 100.0, lbfgs_memory: 8 }
    }
}

/// Constraint values at the last `k`, shared by OpEn's calls for `F₁` at the
/// same point (`JF₁ᵀ d` computes only the rows that `d` weights, on demand).
struct Cache {
    k: Vec<f64>,
    values: Vec<f64>,
}

impl Cache {
    fn at<'a>(&'a mut self, p: &PlanningProblem, k: &[f64]) -> &'a Cache {
        if self.k != k {
            self.k.clear();
            self.k.extend_from_slice(k);
            p.eval_constraints(k, &mut self.values, None);
        }
        self
    }
}

impl Solver for OpenSolver {
    fn name(&self) -> &'static str {
        "open-alm-panoc"
    }

    fn solve(&self, p: &PlanningProblem, k0: &[f64], deadline: Instant) -> SolverOutcome {
        let n = p.dof();
        let m = p.constraint_count();
        let mut k: Vec<f64> = k0.iter().map(|x| x.clamp(-1.0, 1.0)).collect();
        let now = Instant::now();
        if now >= deadline {
            return SolverOutcome { k, status: "timeout".into(), iterations: 0 };
        }
        let cache = RefCell::new(Cache { k: vec![f64::NAN; n], values: vec![0.0; m] });
        let f = |u: &[f64], c: &mut f64| -> Result<(), optimization_engine::SolverError> {
            *c = p.objective.cost_grad(u, None);
            Ok(())
        };
        let df = |u: &[f64], g: &mut [f64]| -> Result<(), optimization_engine::SolverError> {
            p.objective.cost_grad(u, Some(g));
            Ok(())
        };
        let f1 = |u: &[f64], out: &mut [f64]| -> Result<(), optimization_engine::SolverError> {
            out.copy_from_slice(&cache.borrow_mut().at(p, u).values);
            Ok(())
        };
        let jf1t = |u: &[f64], d: &[f64], out: &mut [f64]| -> Result<(), optimization_engine::SolverError> {
            p.jacobian_t_product(u, d, out);
            Ok(())
        };
        let lo = vec![-1.0; n];
        let hi = vec![1.0; n];
        let bounds = Rectangle::new(Some(&lo), Some(&hi));
        if m == 0 {
            // Only the box: OpEn still needs an F₁; use none and PANOC through the ALM with n1 = 0.
            let factory = AlmFactory::new(f, df, NO_MAPPING, optimization_engine::alm::NO_JACOBIAN_MAPPING, NO_MAPPING, optimization_engine::alm::NO_JACOBIAN_MAPPING, optimization_engine::alm::NO_SET, 0);
            let problem = AlmProblem::new(
                bounds,
                optimization_engine::alm::NO_SET,
                optimization_engine::alm::NO_SET,
                |u: &[f64], xi: &[f64], c: &mut f64| factory.psi(u, xi, c),
                |u: &[f64], xi: &[f64], g: &mut [f64]| factory.d_psi(u, xi, g),
                NO_MAPPING,
                NO_MAPPING,
                0,
                0,
            );
            let mut alm_cache = AlmCache::new(PANOCCache::new(n, self.tolerance, self.lbfgs_memory), 0, 0);
            let mut opt = AlmOptimizer::new(&mut alm_cache, problem).with_max_outer_iterations(1).with_max_inner_iterations(self.max_inner_iterations).with_max_duration(deadline - now);
            return finish(opt.solve(&mut k), k);
        }
        let c_lo = vec![f64::NEG_INFINITY; m];
        let c_hi = vec![0.0; m];
        let y_lo = vec![0.0; m];
        let y_hi = vec![1e12; m];
        let factory = AlmFactory::new(f, df, Some(f1), Some(jf1t), NO_MAPPING, optimization_engine::alm::NO_JACOBIAN_MAPPING, Some(Rectangle::new(Some(&c_lo), Some(&c_hi))), 0);
        let problem = AlmProblem::new(
            bounds,
            Some(Rectangle::new(Some(&c_lo), Some(&c_hi))),
            Some(Rectangle::new(Some(&y_lo), Some(&y_hi))),
            |u: &[f64], xi: &[f64], c: &mut f64| factory.psi(u, xi, c),
            |u: &[f64], xi: &[f64], g: &mut [f64]| factory.d_psi(u, xi, g),
            Some(f1),
            NO_MAPPING,
            m,
            0,
        );
        let mut alm_cache = AlmCache::new(PANOCCache::new(n, self.tolerance, self.lbfgs_memory), m, 0);
        let mut opt = AlmOptimizer::new(&mut alm_cache, problem)
            .with_max_outer_iterations(self.max_outer_iterations)
            .with_max_inner_iterations(self.max_inner_iterations)
            .with_max_duration(deadline - now)
            .with_epsilon_tolerance(self.tolerance)
            .with_delta_tolerance(1e-4)
            .with_initial_penalty(self.initial_penalty)
            .with_penalty_update_factor(5.0);
        finish(opt.solve(&mut k), k)
    }
}

fn finish(r: Result<optimization_engine::alm::AlmOptimizerStatus, optimization_engine::SolverError>, k: Vec<f64>) -> SolverOutcome {
    // The iterate is the solver's; clamp against any drift outside the box.
    let k: Vec<f64> = k.iter().map(|x| if x.is_finite() { x.clamp(-1.0, 1.0) } else { 0.0 }).collect();
    match r {
        Ok(s) => {
            let status = match s.exit_status() {
                ExitStatus::Converged => "converged",
                ExitStatus::NotConvergedIterations => "iterations",
                ExitStatus::NotConvergedOutOfTime => "timeout",
            };
            SolverOutcome { k, status: status.into(), iterations: s.num_inner_iterations() }
        }
        Err(e) => SolverOutcome { k, status: format!("error: {e:?}"), iterations: 0 },
    }
}
