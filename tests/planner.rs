//! End-to-end tests of the planner (Alg. 2 and 3): goals are reached in free
//! space, an obstacle wall ends in a safe stop, a solver timeout brakes, every
//! accepted plan's certificate has all bounds below zero, and a rejected
//! candidate is never certified.

mod common;

use rand::Rng;
use waitr::certificate::Certificate;
use waitr::constraints::BoxObstacle;
use waitr::control::{Gains, TrackingBounds};
use waitr::dynamics::{eigen_bounds_cached, frame_poses, EigenBoundOptions};
use waitr::model::{builtin, Model};
use waitr::planner::hlp::StraightLine;
use waitr::planner::*;
use waitr::trajectory::DesiredState;

fn bounds(model: &Model) -> TrackingBounds {
    let (eig, _) = eigen_bounds_cached(model, None, &EigenBoundOptions::default()).unwrap();
    TrackingBounds::new(Gains::default(), eig.sigma_m, eig.sigma_max).unwrap()
}

/// Level the tray with the wrist joints 5 and 6 (the solver the worlds use).
fn level(model: &Model, mut q: Vec<f64>) -> Vec<f64> {
    let ranges = waitr::planner::hlp::level::joint_ranges(model, 0.0);
    assert!(waitr::planner::hlp::level::level_wrist(model, &mut q, &ranges), "cannot level the tray at {q:?}");
    q
}

fn planner(model: &Model, method: Method, obstacles: Vec<BoxObstacle>) -> Planner<'_> {
    let mut s = PlannerSettings::for_model(model, method);
    // Tests run beside other tests: a generous wall-clock cap keeps them deterministic.
    s.time_limit = Some(std::time::Duration::from_secs(30));
    Planner::new(model, bounds(model), s, obstacles)
}

/// Every plan certificate's bounds are all below zero, every certificate
/// round-trips through its JSON line with a matching digest.
fn check_certificates(certs: &[Certificate]) -> usize {
    let mut bounds = 0;
    for c in certs {
        let back = Certificate::from_line(&c.to_line(), "test", c.iteration + 1).unwrap();
        assert_eq!(&back, c);
        if c.decision == "plan" {
            assert_eq!(c.intervals.len(), c.n_t);
            for ib in &c.intervals {
                for b in ib.families().into_iter().flatten() {
                    assert!(b.upper < 0.0 && b.margin == -b.upper, "iteration {}: bound {b:?}", c.iteration);
                    bounds += 1;
                }
            }
        }
    }
    bounds
}

#[test]
fn planner_reaches_a_goal_in_free_space_with_every_iteration_certified() {
    let model = builtin();
    let start = level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let goal = level(&model, vec![0.25, -0.35, 0.1, -1.35, 0.0, 0.5, 0.0]);
    let p = planner(&model, Method::Waitr, vec![]);
    let mut exec = NominalExecutor::default();
    let rec = run_trial(&p, &start, &goal, &mut StraightLine::new(&model, 0.1), &mut exec, &TrialSettings::default()).unwrap();
    assert_eq!(rec.outcome, Outcome::Goal, "{:?}", rec.stop_reason);
    assert_eq!(rec.certificates.len(), rec.plans.len());
    let n = check_certificates(&rec.certificates);
    eprintln!("goal after {} iterations, {n} certified bounds", rec.plans.len());
    assert!(n >= rec.plans.len() * 128 * 6);
    // Chained: each plan starts at the previous plan's desired state at t_p.
    for w in rec.plans.windows(2) {
        let (q, qd, qdd) = w[0].eval(1.0);
        assert_eq!(w[1].start, DesiredState { q, qd, qdd });
    }
    // The last plan comes to rest within the goal tolerance.
    let last = rec.plans.last().unwrap();
    assert!(at_goal(&last.eval(last.t_f).0, &goal, &[false; 7], std::f64::consts::PI / 30.0));
}

#[test]
fn planner_solver_timeout_brakes_and_stops_safely() {
    let model = builtin();
    let start = level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let goal = level(&model, vec![0.5, -0.3, 0.1, -1.3, 0.0, 0.5, 0.0]);
    let mut s = PlannerSettings::for_model(&model, Method::Waitr);
    // No time at all: the first iteration cannot certify anything.
    s.time_limit = Some(std::time::Duration::ZERO);
    let p = Planner::new(&model, bounds(&model), s, vec![]);
    let rec = run_trial(&p, &start, &goal, &mut StraightLine::new(&model, 0.1), &mut NominalExecutor::default(), &TrialSettings::default()).unwrap();
    assert_eq!(rec.outcome, Outcome::SafeStop);
    assert_eq!(rec.certificates.len(), 1);
    let c = &rec.certificates[0];
    assert_eq!((c.decision.as_str(), c.k.is_none(), c.intervals.len()), ("brake", true, 0));
    assert!(rec.plans.is_empty());
    check_certificates(&rec.certificates);
}

/// Obstacles placed by `at(angle)` around the base's z axis, at the first
/// angle (from 0, in steps of 0.005 rad) where they clear the arm at `q`,
/// plus `extra`.
/// The sign is that of the tray's motion about z when joint 1 increases.
fn first_clear(model: &Model, q: &[f64], extra: f64, at: impl Fn(f64) -> Vec<BoxObstacle>) -> Vec<BoxObstacle> {
    let azimuth = |q: &[f64]| {
        let p = frame_poses(model, q).last().unwrap().p;
        p[1].atan2(p[0])
    };
    let mut moved = q.to_vec();
    moved[0] += 0.01;
    let sign = (azimuth(&moved) - azimuth(q)).signum();
    let mut a = 0.0;
    while !waitr::constraints::obstacles_overlapping(model, q, &at(sign * a)).is_empty() {
        a += 0.005;
        assert!(a < 1.0, "no clear placement");
    }
    at(sign * (a + extra))
}

fn rotated_z(p: [f64; 3], a: f64) -> [f64; 3] {
    [p[0] * a.cos() - p[1] * a.sin(), p[0] * a.sin() + p[1] * a.cos(), p[2]]
}

/// A wall of boxes just ahead of the tray, across the path of joint 1.
fn wall(model: &Model, q: &[f64]) -> Vec<BoxObstacle> {
    let tray = frame_poses(model, q).last().unwrap().p;
    first_clear(model, q, 0.05, |a| (0..9).map(|i| BoxObstacle::axis_aligned(rotated_z([tray[0], tray[1], tray[2] - 0.6 + 0.15 * i as f64], a), [0.08, 0.08, 0.08])).collect())
}

#[test]
fn planner_stops_safely_before_an_obstacle_wall() {
    let model = builtin();
    let start = level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let goal = level(&model, vec![0.6, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let obstacles = wall(&model, &start);
    assert!(waitr::constraints::obstacles_overlapping(&model, &start, &obstacles).is_empty(), "the wall must not touch the start");
    let p = planner(&model, Method::Waitr, obstacles.clone());
    let mut settings = TrialSettings::default();
    settings.max_iterations = 25;
    let rec = run_trial(&p, &start, &goal, &mut StraightLine::new(&model, 0.1), &mut NominalExecutor::default(), &settings).unwrap();
    assert_eq!(rec.outcome, Outcome::SafeStop, "{:?}", rec.stop_reason);
    check_certificates(&rec.certificates);
    // Whatever was executed (each plan to t_p, the last to rest) misses the wall
    // at the desired configurations, densely sampled.
    let mut checked = 0;
    for (i, plan) in rec.plans.iter().enumerate() {
        let end = if i + 1 == rec.plans.len() { plan.t_f } else { 1.0 };
        for s in 0..=200 {
            let q = plan.eval(end * s as f64 / 200.0).0;
            assert!(waitr::constraints::obstacles_overlapping(&model, &q, &obstacles).is_empty(), "plan {i} hits the wall");
            checked += 1;
        }
    }
    eprintln!("wall: safe stop after {} plans ({:?}); {checked} configurations checked", rec.plans.len(), rec.stop_reason);
    assert!(checked > 0);
}

#[test]
fn planner_never_certifies_a_rejected_candidate() {
    // An obstacle that the plan k = 1 on joint 1 sweeps through but k = −1 avoids:
    // certify must reject the first and may accept the second.
    let model = builtin();
    let start = level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let mut end = start.clone();
    end[0] += std::f64::consts::PI / 72.0;
    let tray = frame_poses(&model, &start).last().unwrap().p;
    // Clear of the arm's reachable set at the start (tracking error
    // included: ε_p on 7 joints moves the tray by centimetres), but close
    // enough that the sweep of k_1 = 1 toward it cannot be certified.
    let ob = first_clear(&model, &start, 0.06, |a| vec![BoxObstacle::axis_aligned(rotated_z(tray, a), [0.01, 0.01, 0.01])]);
    let p = planner(&model, Method::Waitr, ob.clone());
    let problem = p.problem(&DesiredState::at_rest(start.clone()), &end).unwrap();
    // ARMOUR skips the wrench sets; its collision and limit constraints are
    // WAITR's, float for float.
    let armour = planner(&model, Method::Armour, ob).problem(&DesiredState::at_rest(start.clone()), &end).unwrap();
    assert!(!problem.collision.is_empty() && !problem.limits.is_empty(), "nothing to compare");
    assert_eq!(format!("{:?}", (&armour.limits, &armour.collision)), format!("{:?}", (&problem.limits, &problem.collision)));
    let mut hit = vec![0.0; 7];
    hit[0] = 1.0;
    let r = problem.certify(&hit).unwrap_err();
    assert_eq!(r.family, "collision");
    let mut away = vec![0.0; 7];
    away[0] = -1.0;
    let kept = problem.certify(&away);
    assert!(kept.is_ok(), "moving away is certified: {kept:?}");
    // The ARMOUR problem has no contact constraints, WAITR's has 128 × 3.
    let a = planner(&model, Method::Armour, vec![]).problem(&DesiredState::at_rest(start.clone()), &end).unwrap();
    let w = planner(&model, Method::Waitr, vec![]).problem(&DesiredState::at_rest(start), &end).unwrap();
    assert_eq!((a.contact.len(), w.contact.len()), (0, 128));
}

/// A solver that stalls where it starts unless it starts at the centre
/// `k = 0`, where the real one takes over; it counts its runs.
struct StallsOffCentre {
    real: OpenSolver,
    runs: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Solver for StallsOffCentre {
    fn name(&self) -> &'static str {
        "stalls-off-centre"
    }
    fn solve(&self, problem: &PlanningProblem, k0: &[f64], deadline: std::time::Instant) -> SolverOutcome {
        self.runs.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if k0.iter().all(|&x| x == 0.0) {
            self.real.solve(problem, k0, deadline)
        } else {
            SolverOutcome { k: k0.to_vec(), status: "iterations".into(), iterations: 7 }
        }
    }
}

#[test]
fn planner_restarts_a_stalled_solver_from_the_centre() {
    // The warm start sweeps into an obstacle (certify rejects it) and the
    // solver stalls there: the restart from k = 0 finds a certified plan,
    // and the certificate says so. Without the restart the iteration brakes.
    let model = builtin();
    let start = level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let mut end = start.clone();
    end[0] -= std::f64::consts::PI / 72.0;
    let tray = frame_poses(&model, &start).last().unwrap().p;
    let ob = first_clear(&model, &start, 0.06, |a| vec![BoxObstacle::axis_aligned(rotated_z(tray, a), [0.01, 0.01, 0.01])]);
    let mut hit = vec![0.0; 7];
    hit[0] = 1.0;
    let desired = DesiredState::at_rest(start.clone());
    let stalled = |restart: bool| {
        let mut p = planner(&model, Method::Waitr, ob.clone());
        p.settings.restart_from_centre = restart;
        let runs = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        p.solver = Box::new(StallsOffCentre { real: OpenSolver::default(), runs: runs.clone() });
        (p, runs)
    };
    let runs_of = |r: &std::sync::Arc<std::sync::atomic::AtomicUsize>| r.load(std::sync::atomic::Ordering::SeqCst);
    let (p, runs) = stalled(true);
    assert_eq!(p.problem(&desired, &end).unwrap().certify(&hit).unwrap_err().family, "collision", "the warm start must be rejected");
    let out = p.plan_iteration(3, &desired, &end, &hit).unwrap();
    let c = &out.certificate;
    assert_eq!(c.decision, "plan", "{:?}", out.rejection);
    assert_eq!((c.solver.restarts, c.solver.iterations > 7), (1, true), "{:?}", c.solver);
    assert!(out.plan.is_some() && c.k.as_ref().is_some_and(|k| k != &hit));
    assert!(check_certificates(std::slice::from_ref(c)) >= 128 * 6);
    assert!(c.to_line().contains("\"restarts\":1"));
    assert_eq!(runs_of(&runs), 2);
    let (p, runs) = stalled(false);
    let off = p.plan_iteration(3, &desired, &end, &hit).unwrap();
    assert_eq!(runs_of(&runs), 1);
    assert_eq!((off.certificate.decision.as_str(), off.certificate.solver.restarts), ("brake", 0));
    assert_eq!(off.rejection.map(|r| r.family), Some("collision"));
    assert!(!off.certificate.to_line().contains("restarts"), "no restarts, no field: the form of older certificates");
}

#[test]
fn planner_objective_gradient_matches_finite_differences() {
    let start = DesiredState { q: vec![0.1, -0.4, 0.2, -1.4, 0.1, 0.4, 3.0], qd: vec![0.05; 7], qdd: vec![-0.02; 7] };
    let mut plan = waitr::trajectory::PlanSettings::for_joints(7);
    plan.t_p = 1.0;
    let obj = Objective { start, plan, waypoint: vec![0.2, -0.3, 0.1, -1.3, 0.0, 0.5, -3.0], continuous: vec![false, false, false, false, false, false, true] };
    let k = [0.3, -0.2, 0.9, -0.7, 0.1, 0.5, -0.4];
    let mut g = [0.0; 7];
    obj.cost_grad(&k, Some(&mut g));
    for j in 0..7 {
        let h = 1e-6;
        let (mut a, mut b) = (k, k);
        a[j] += h;
        b[j] -= h;
        let fd = (obj.cost_grad(&a, None) - obj.cost_grad(&b, None)) / (2.0 * h);
        assert!((fd - g[j]).abs() <= 1e-6 * (1.0 + fd.abs()), "joint {j}: {fd} vs {}", g[j]);
    }
    // The continuous joint wraps: 3.0 → −3.0 is 0.28 rad apart, not 6.
    let c = obj.cost_grad(&[0.0; 7], None);
    assert!(c < 1.0, "wrapped cost {c}");
}

/// Shows the optimiser every row, including those no `k` can make active.
fn watch_every_row(problem: &mut waitr::planner::PlanningProblem) {
    problem.watched_contact = (0..problem.contact.len()).collect();
    problem.watched_limits = (0..problem.limits.len()).collect();
    problem.watched_collision = problem.collision.groups().iter().map(|g| (0..g.constraints.len()).collect()).collect();
}

#[test]
fn planner_hides_only_rows_that_no_k_makes_active() {
    // The rows left out of the optimiser's view (contact, limits, collision)
    // are negative at every sampled `k`, vertices of the box included, when
    // evaluated as the optimiser would; each family hides some rows.
    let model = builtin();
    // The experiment's first world: ten obstacles, some near the arm.
    let world = waitr::experiment::random_world(&model, waitr::experiment::trial_seed(0, 0), &waitr::experiment::WorldSettings::default()).unwrap();
    let start = DesiredState { q: world.start.clone(), qd: vec![0.1, -0.1, 0.1, 0.1, -0.1, 0.1, 0.1], qdd: vec![0.1; 7] };
    let p = planner(&model, Method::Waitr, world.obstacles.clone());
    let mut problem = p.problem(&start, &world.goal).unwrap();
    // Row numbers of the hidden rows once every row is watched.
    let mut hidden = Vec::new();
    let mut row = 0;
    for i in 0..problem.contact.len() {
        if !problem.watched_contact.contains(&i) {
            hidden.extend([("contact", row), ("contact", row + 1), ("contact", row + 2)]);
        }
        row += 3;
    }
    for i in 0..problem.limits.len() {
        if !problem.watched_limits.contains(&i) {
            hidden.push(("limit", row));
        }
        row += 1;
    }
    for (g, group) in problem.collision.groups().iter().enumerate() {
        for i in 0..group.constraints.len() {
            if !problem.watched_collision[g].contains(&i) {
                hidden.push(("collision", row));
            }
            row += 1;
        }
    }
    let seen = problem.constraint_count();
    watch_every_row(&mut problem);
    let m = problem.constraint_count();
    assert_eq!(m, row);
    assert_eq!(m - hidden.len(), seen);
    for family in ["contact", "limit", "collision"] {
        assert!(hidden.iter().any(|h| h.0 == family), "no hidden {family} row");
    }
    let mut r = common::rng(11);
    let mut checked = 0usize;
    let mut v = vec![0.0; m];
    for s in 0..200 {
        let k: Vec<f64> = (0..7).map(|_| if s % 2 == 0 { if r.gen_bool(0.5) { 1.0 } else { -1.0 } } else { r.gen_range(-1.0..=1.0) }).collect();
        problem.eval_constraints(&k, &mut v, None);
        for &(family, row) in &hidden {
            assert!(v[row] < 0.0, "hidden {family} row {row} is {} at {k:?}", v[row]);
            checked += 1;
        }
    }
    eprintln!("hidden rows: {} of {m} ({} collision), {checked} values checked", hidden.len(), hidden.iter().filter(|h| h.0 == "collision").count());
    assert!(checked >= 200 * hidden.len() && checked > 0);
}

#[test]
fn planner_rows_do_not_depend_on_the_facet_windows() {
    // The collision rows rescan only the facets a constraint's last full
    // scan kept near its point. Along walks of `k` with steps from 1e-6 to
    // 0.5 (as an optimiser's iterates move), every value, gradient and Jᵀd
    // must be the floats of a problem that scans every facet afresh (a clone
    // starts with empty windows); also after the watched rows change.
    let model = builtin();
    let world = waitr::experiment::random_world(&model, waitr::experiment::trial_seed(0, 0), &waitr::experiment::WorldSettings::default()).unwrap();
    let start = DesiredState { q: world.start.clone(), qd: vec![0.1, -0.1, 0.1, 0.1, -0.1, 0.1, 0.1], qdd: vec![0.1; 7] };
    let mut problem = planner(&model, Method::Waitr, world.obstacles.clone()).problem(&start, &world.goal).unwrap();
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    let mut r = common::rng(23);
    let mut compared = 0usize;
    for walk in 0..2 {
        if walk == 1 {
            // Windows stay keyed by constraint when the watched rows change.
            watch_every_row(&mut problem);
        }
        let (m, n) = (problem.constraint_count(), 7);
        let collision_rows = problem.watched_collision.iter().map(Vec::len).sum::<usize>();
        assert!(collision_rows > 50, "{collision_rows} collision rows in view");
        let mut k: Vec<f64> = (0..n).map(|_| r.gen_range(-0.5..0.5)).collect();
        for _ in 0..60 {
            let step = 10f64.powf(r.gen_range(-6.0..-0.3));
            k.iter_mut().for_each(|x| *x = (*x + r.gen_range(-step..step)).clamp(-1.0, 1.0));
            let d: Vec<f64> = (0..m).map(|_| if r.gen_bool(0.3) { r.gen_range(-5.0..5.0) } else { 0.0 }).collect();
            let fresh = problem.clone();
            let run = |p: &waitr::planner::PlanningProblem| {
                let (mut values, mut jac, mut jtd) = (vec![f64::NAN; m], vec![f64::NAN; m * n], vec![f64::NAN; n]);
                p.eval_constraints(&k, &mut values, Some(&mut jac));
                p.jacobian_t_product(&k, &d, &mut jtd);
                (bits(&values), bits(&jac), bits(&jtd))
            };
            assert!(run(&problem) == run(&fresh), "rows differ from a fresh scan at {k:?}");
            compared += m;
        }
    }
    assert!(compared > 120 * 100, "{compared} rows compared");
}

#[test]
fn planner_watches_a_limit_row_the_optimiser_reads_as_violated() {
    // A torque row reads `0.1 · excess + margin` to the optimiser. One whose
    // bound over every `k` is −5 · margin N·m reads +0.5 · margin: below its
    // limit, yet violated as the optimiser sees it, so it must stay in view.
    // At −20 · margin it reads −margin everywhere and may be hidden.
    use waitr::constraints::{Component, KPoly, LimitKind};
    let model = builtin();
    let start = level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]);
    let problem = planner(&model, Method::Armour, vec![]).problem(&DesiredState::at_rest(start.clone()), &start).unwrap();
    let m = problem.solver_margin;
    let i = problem.limits.iter().position(|l| l.kind == LimitKind::Torque).expect("a torque row");
    let k = vec![0.3; 7];
    let mut checked = 0;
    for (excess, seen) in [(-5.0 * m, true), (-20.0 * m, false)] {
        let mut limits = problem.limits.clone();
        // `|0| + excess`: a torque that is exactly zero, with its limit at `−excess`.
        limits[i].comp = Component { poly: KPoly::constant(0.0), radius: 0.0 };
        limits[i].offset = excess;
        assert!(limits[i].upper_over_all_k() < -m, "the row is below its limit by more than the margin");
        let moved = PlanningProblem::new(problem.objective.clone(), vec![], limits, problem.collision.clone(), m);
        let row = moved.watched_limits.iter().position(|&w| w == i);
        assert_eq!(row.is_some(), seen, "excess {excess} N·m");
        if let Some(row) = row {
            let mut v = vec![0.0; moved.constraint_count()];
            moved.eval_constraints(&k, &mut v, None);
            assert!(v[row] > 0.0, "the optimiser reads {} for the row", v[row]);
            checked += 1;
        }
    }
    assert_eq!(checked, 1);
}

#[test]
fn planner_constraint_gradients_match_finite_differences() {
    // Every watched constraint row against central differences, at random k
    // away from kinks (rows whose one-sided slopes disagree are skipped and
    // counted; most rows are smooth at a random point).
    let model = builtin();
    let start = DesiredState { q: level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]), qd: vec![0.05, -0.04, 0.03, 0.05, -0.02, 0.01, 0.02], qdd: vec![0.02; 7] };
    let tray = frame_poses(&model, &start.q).last().unwrap().p;
    let ob = first_clear(&model, &start.q, 0.08, |a| vec![BoxObstacle::axis_aligned(rotated_z(tray, a), [0.03, 0.03, 0.03])]);
    let p = planner(&model, Method::Waitr, ob);
    let mut problem = p.problem(&start, &start.q).unwrap();
    // Every row, including those the optimiser never needs to see here.
    watch_every_row(&mut problem);
    let (m, n) = (problem.constraint_count(), 7);
    assert!(!problem.contact.is_empty() && !problem.collision.is_empty(), "the test needs contact and collision rows");
    let mut r = common::rng(5);
    let (mut checked, mut kinks) = (0usize, 0usize);
    for _ in 0..5 {
        let k: Vec<f64> = (0..n).map(|_| r.gen_range(-0.9..0.9)).collect();
        let (mut v, mut jac) = (vec![0.0; m], vec![0.0; m * n]);
        problem.eval_constraints(&k, &mut v, Some(&mut jac));
        let h = 1e-6;
        for j in 0..n {
            let (mut a, mut b) = (k.clone(), k.clone());
            a[j] += h;
            b[j] -= h;
            let (mut va, mut vb) = (vec![0.0; m], vec![0.0; m]);
            problem.eval_constraints(&a, &mut va, None);
            problem.eval_constraints(&b, &mut vb, None);
            for row in 0..m {
                let (fwd, bwd) = ((va[row] - v[row]) / h, (v[row] - vb[row]) / h);
                let scale = 1.0 + fwd.abs().max(bwd.abs());
                if (fwd - bwd).abs() > 1e-3 * scale {
                    kinks += 1;
                    continue;
                }
                let fd = (va[row] - vb[row]) / (2.0 * h);
                assert!((fd - jac[row * n + j]).abs() <= 1e-4 * scale, "row {row}, k_{j}: analytic {} vs {fd}", jac[row * n + j]);
                checked += 1;
            }
        }
    }
    eprintln!("constraint gradients: {checked} entries checked, {kinks} at kinks skipped ({m} rows)");
    assert!(checked > 10 * kinks && checked > 1000);
    // The solver's `Jᵀ d` computes only the rows `d` weights: the same floats
    // as the whole Jacobian's rows summed in order, for sparse and dense `d`.
    let mut products = 0usize;
    for density in [0.0, 0.02, 0.3, 1.0] {
        let k: Vec<f64> = (0..n).map(|_| r.gen_range(-1.0..1.0)).collect();
        let d: Vec<f64> = (0..m).map(|_| if r.gen_bool(density) { r.gen_range(-5.0..5.0) } else { 0.0 }).collect();
        let (mut v, mut jac) = (vec![0.0; m], vec![0.0; m * n]);
        problem.eval_constraints(&k, &mut v, Some(&mut jac));
        let mut want = vec![0.0; n];
        for (row, &di) in d.iter().enumerate().filter(|(_, di)| **di != 0.0) {
            for j in 0..n {
                want[j] += jac[row * n + j] * di;
            }
        }
        let mut got = vec![f64::NAN; n];
        problem.jacobian_t_product(&k, &d, &mut got);
        assert_eq!(got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), want.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "density {density}: {got:?} vs {want:?}");
        products += d.iter().filter(|x| **x != 0.0).count();
    }
    assert!(products > m, "Jᵀd compared on {products} weighted rows of {m}");
    // The rows are computed in parallel: values, Jacobian and Jᵀd must be
    // the same floats on one thread and on four, at random points and at
    // vertices of the box.
    let pool = |threads: usize| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let (one, four) = (pool(1), pool(4));
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    let mut compared = 0usize;
    for trial in 0..6 {
        let k: Vec<f64> = (0..n).map(|_| if trial % 2 == 0 { r.gen_range(-1.0..1.0) } else if r.gen_bool(0.5) { 1.0 } else { -1.0 }).collect();
        let d: Vec<f64> = (0..m).map(|_| if r.gen_bool(0.3) { r.gen_range(-5.0..5.0) } else { 0.0 }).collect();
        let run = |p: &rayon::ThreadPool| {
            p.install(|| {
                let (mut values, mut with_jac, mut jac, mut jtd) = (vec![f64::NAN; m], vec![f64::NAN; m], vec![f64::NAN; m * n], vec![f64::NAN; n]);
                problem.eval_constraints(&k, &mut values, None);
                problem.eval_constraints(&k, &mut with_jac, Some(&mut jac));
                problem.jacobian_t_product(&k, &d, &mut jtd);
                (bits(&values), bits(&with_jac), bits(&jac), bits(&jtd))
            })
        };
        let (a, b) = (run(&one), run(&four));
        assert!(a.0 == b.0 && a.1 == b.1 && a.0 == a.1, "values differ between 1 and 4 threads, or with the Jacobian, at k {k:?}");
        assert!(a.2 == b.2 && a.3 == b.3, "Jacobian or Jᵀd differs between 1 and 4 threads at k {k:?}");
        assert!(a.0.iter().chain(&a.2).all(|&x| !f64::from_bits(x).is_nan()), "a row was not written at k {k:?}");
        compared += m;
    }
    assert!(compared == 6 * m && m > 100, "{compared} rows compared ({m} rows)");
}

#[test]
fn coarse_first_wrench_leaves_the_optimisers_problem_unchanged() {
    // With the contact wrench first computed per 16 intervals, the optimiser
    // must see the same constraints with the same values and gradients as
    // with the fine sets everywhere; only the certified bounds of intervals
    // it never sees may be looser. Starts: a level tray at rest and a
    // moving one, toward a waypoint beside them.
    let model = builtin();
    let obstacles = vec![BoxObstacle::axis_aligned([0.5, -0.3, 0.4], [0.04, 0.04, 0.04])];
    let mut fine = planner(&model, Method::Waitr, obstacles.clone());
    fine.settings.coarse_wrench_split = 0;
    let coarse = planner(&model, Method::Waitr, obstacles);
    assert!(coarse.settings.coarse_wrench_split > coarse.settings.reach.wrench_split, "the default must use the coarse pass");
    // A level tray at rest (every contact row settles), and a start of a
    // graph-planner trial (world seed 7, iteration 10), where the braking
    // half's contact rows stay in view.
    let starts = [
        DesiredState::at_rest(level(&model, vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0])),
        DesiredState {
            q: vec![-2.443635373267926, -1.6060482786357775, 1.214027123407657, 1.139024638368033, 1.1641732764861399, 0.3653402527450954, -2.578137189087616],
            qd: vec![-0.02914116453754431, 0.05290656806708816, 0.05094051723713301, 0.01605018059686362, -0.04106713183637261, -0.03172436258153506, -0.030484229989085586],
            qdd: vec![0.017707554054988556, 0.052737469086166576, 0.050777702111019146, 0.015998881310695073, -0.0409358078251701, -0.03162291477256404, -0.03038674786214212],
        },
    ];
    let mut r = common::rng(5);
    let (mut compared, mut looser) = (0usize, 0usize);
    for start in &starts {
        let waypoint: Vec<f64> = start.q.iter().map(|x| x + 0.1).collect();
        let (a, b) = (fine.problem(start, &waypoint).unwrap(), coarse.problem(start, &waypoint).unwrap());
        let m = a.constraint_count();
        assert_eq!(m, b.constraint_count());
        eprintln!("start at q̇ = {:?}: {m} constraints seen", &start.qd[..2]);
        for _ in 0..20 {
            let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
            let (mut va, mut vb) = (vec![0.0; m], vec![0.0; m]);
            let (mut ga, mut gb) = (vec![0.0; m * 7], vec![0.0; m * 7]);
            a.eval_constraints(&k, &mut va, Some(&mut ga));
            b.eval_constraints(&k, &mut vb, Some(&mut gb));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&va), bits(&vb), "values at {k:?}");
            assert_eq!(bits(&ga), bits(&gb), "gradients at {k:?}");
            compared += m;
            // Both certify k or both reject it; the coarse bounds may differ
            // (they are usually looser) but must prove the same.
            match (a.certify(&k), b.certify(&k)) {
                (Ok(fa), Ok(fb)) => {
                    for (x, y) in fa.iter().zip(&fb) {
                        for (p, q) in [(&x.separation, &y.separation), (&x.slip, &y.slip), (&x.tip, &y.tip)] {
                            if let (Some(p), Some(q)) = (p, q) {
                                looser += usize::from(q.upper > p.upper);
                                assert!(q.upper < 0.0);
                            }
                        }
                        assert_eq!(format!("{:?}", (&x.collision, &x.joint_position, &x.joint_velocity, &x.torque)), format!("{:?}", (&y.collision, &y.joint_position, &y.joint_velocity, &y.torque)));
                    }
                }
                (Err(_), Err(_)) => {}
                (x, y) => panic!("certify disagrees at {k:?}: fine {:?}, coarse {:?}", x.is_ok(), y.is_ok()),
            }
        }
    }
    eprintln!("coarse first: {compared} constraint values compared; {looser} certified contact bounds looser");
    assert!(looser > 0, "the coarse pass kept no wrench: nothing was compared");
    assert!(compared > 0, "no constraint was seen");
}
