//! One planning iteration's optimisation problem (MATH §8, WAITR Alg. 2):
//!
//! `min_{k ∈ [−1, 1]^n} ‖wrap(q_d(t_p; k) − q_waypoint)‖²` subject to every
//! constraint of the iteration `≤ 0`, each a cheap polynomial in `k` built
//! from the reachable sets (no set work happens here).
//!
//! The optimiser sees the constraints tightened by `solver_margin` (so that
//! an iterate that nearly satisfies them usually passes the rigorous check);
//! acceptance is decided only by [`PlanningProblem::certify`], which
//! re-evaluates every bound in interval arithmetic at the candidate `k`.

use crate::certificate::{Bound, IntervalBounds};
use crate::constraints::{CollisionSet, ContactConstraint, LimitConstraint, LimitKind};
use super::hlp::wrap_angle;
use crate::trajectory::{poly3, DesiredState, PlanSettings, A, B, C};

/// The objective's ingredients.
#[derive(Clone, Debug)]
pub struct Objective {
    pub start: DesiredState,
    pub plan: PlanSettings,
    pub waypoint: Vec<f64>,
    /// Joints without position limits: differences are wrapped to `(−π, π]`.
    pub continuous: Vec<bool>,
}

impl Objective {
    /// Cost and gradient: `q_d(t_p; k) = base + η ∘ k · c(t_p/t_f)`.
    pub fn cost_grad(&self, k: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let tf = self.plan.t_f;
        let s = (self.plan.t_p / tf).clamp(0.0, 1.0);
        let (a, b, c) = (poly3(&A, s).0, poly3(&B, s).0, poly3(&C, s).0);
        let mut cost = 0.0;
        let mut g = grad;
        for j in 0..k.len() {
            let q = self.start.q[j] + self.start.qd[j] * tf * a + self.start.qdd[j] * tf * tf * b + self.plan.eta[j] * k[j] * c;
            let mut d = q - self.waypoint[j];
            if self.continuous[j] {
                d = wrap_angle(d);
            }
            cost += d * d;
            if let Some(g) = g.as_deref_mut() {
                g[j] = 2.0 * d * self.plan.eta[j] * c;
            }
        }
        cost
    }
}

/// The constraints of one iteration.
#[derive(Clone, Debug)]
pub struct PlanningProblem {
    pub objective: Objective,
    /// Empty for the ARMOUR baseline.
    pub contact: Vec<ContactConstraint>,
    pub limits: Vec<LimitConstraint>,
    pub collision: CollisionSet,
    /// Tightening the optimiser works with (its constraints are `h + margin ≤ 0`).
    pub solver_margin: f64,
    /// Indices of the contact and limit constraints the optimiser sees: those
    /// that are not below `−solver_margin` for every `k` (the others can
    /// never be active; `certify` still checks all of them).
    pub watched_contact: Vec<usize>,
    pub watched_limits: Vec<usize>,
}

/// Why a candidate `k` was not certified.
#[derive(Clone, Debug, PartialEq)]
pub struct Rejection {
    pub family: &'static str,
    pub interval: usize,
    pub upper: f64,
}

impl PlanningProblem {
    /// The problem, with the constraints that cannot become active for any
    /// `k` left out of the optimiser's view.
    pub fn new(objective: Objective, contact: Vec<ContactConstraint>, limits: Vec<LimitConstraint>, collision: CollisionSet, solver_margin: f64) -> Self {
        let watched_contact = (0..contact.len())
            .filter(|&i| {
                let v = contact[i].upper_over_all_k();
                !(v.sep < -solver_margin && v.slip < -solver_margin && v.tip < -solver_margin)
            })
            .collect();
        let watched_limits = (0..limits.len()).filter(|&i| !(limits[i].upper_over_all_k() < -solver_margin)).collect();
        PlanningProblem { objective, contact, limits, collision, solver_margin, watched_contact, watched_limits }
    }

    pub fn dof(&self) -> usize {
        self.objective.start.q.len()
    }

    /// Number of scalar constraints the optimiser sees.
    pub fn constraint_count(&self) -> usize {
        3 * self.watched_contact.len() + self.watched_limits.len() + self.collision.len()
    }

    /// Every watched constraint value (tightened by `solver_margin`) and, if
    /// asked, its gradient, in a fixed order: contact (sep, slip, tip per
    /// interval), limits, collision. `grads` is `count × n`, row-major.
    pub fn eval_constraints(&self, k: &[f64], values: &mut [f64], grads: Option<&mut [f64]>) {
        let n = k.len();
        match grads {
            None => self.visit_rows(k, Some(values), |_| false, |_, _| {}),
            Some(g) => self.visit_rows(k, Some(values), |_| true, |row, gr| g[row * n..(row + 1) * n].copy_from_slice(gr)),
        }
    }

    /// `out = J(k)ᵀ d`, the Jacobian of [`PlanningProblem::eval_constraints`]
    /// times `d`, computing only the rows with `d_row ≠ 0` (an augmented
    /// Lagrangian weights only the constraints near activity). The same
    /// floats as forming the whole Jacobian and summing its rows in order.
    pub fn jacobian_t_product(&self, k: &[f64], d: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        self.visit_rows(k, None, |row| d[row] != 0.0, |row, gr| {
            for (o, &g) in out.iter_mut().zip(gr) {
                *o += g * d[row];
            }
        });
    }

    /// Walks the watched constraints in row order, writing values if given and
    /// handing `on_grad` the gradient of every row that `wants` (in row order).
    fn visit_rows(&self, k: &[f64], mut values: Option<&mut [f64]>, wants: impl Fn(usize) -> bool, mut on_grad: impl FnMut(usize, &[f64])) {
        let n = k.len();
        let m = self.solver_margin;
        let mut row = 0;
        let mut cg = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let pw = crate::constraints::PowTable::new(k);
        for c in self.watched_contact.iter().map(|&i| &self.contact[i]) {
            let want: [bool; 3] = std::array::from_fn(|i| wants(row + i));
            let any = want.iter().any(|&w| w);
            if values.is_some() || any {
                let v = c.eval_pw(&pw, any.then_some(&mut cg));
                for (i, x) in [v.sep, v.slip, v.tip].into_iter().enumerate() {
                    if let Some(vals) = values.as_deref_mut() {
                        vals[row + i] = x + m;
                    }
                    if want[i] {
                        on_grad(row + i, &cg[i]);
                    }
                }
            }
            row += 3;
        }
        let mut lg = vec![0.0; n];
        for l in self.watched_limits.iter().map(|&i| &self.limits[i]) {
            let want = wants(row);
            if values.is_some() || want {
                let v = l.eval_pw(&pw, want.then_some(&mut lg[..]));
                // Torque limits in N·m, the rest in rad or rad/s: scale torques
                // to the same order as the others for the penalty.
                let scale = if l.kind == LimitKind::Torque { 0.1 } else { 1.0 };
                if let Some(vals) = values.as_deref_mut() {
                    vals[row] = scale * v + m;
                }
                if want {
                    lg.iter_mut().for_each(|g| *g *= scale);
                    on_grad(row, &lg);
                }
            }
            row += 1;
        }
        let mut jc = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut gr = vec![0.0; n];
        for group in &self.collision.groups {
            let (centre, cons) = (&group.centre, &group.constraints);
            let rows = row..row + cons.len();
            let any = rows.clone().any(&wants);
            if values.is_none() && !any {
                row = rows.end;
                continue;
            }
            // The swept box's centre and its Jacobian, once per box.
            let p: [f64; 3] = group.centre_terms.eval_pw(&pw);
            if any {
                for c in 0..3 {
                    jc[c].iter_mut().for_each(|x| *x = 0.0);
                    centre[c].add_grad_pw(&pw, 1.0, &mut jc[c]);
                }
            }
            for con in cons {
                let rel: [f64; 3] = std::array::from_fn(|c| p[c] - con.obstacle_center[c]);
                let (best, dir) = con.active_facet(&rel);
                // Metres: scaled ×10 so a centimetre counts like a tenth of a radian.
                if let Some(vals) = values.as_deref_mut() {
                    vals[row] = -10.0 * best + m;
                }
                if wants(row) {
                    for (j, out) in gr.iter_mut().enumerate() {
                        *out = -10.0 * (dir[0] * jc[0][j] + dir[1] * jc[1][j] + dir[2] * jc[2][j]);
                    }
                    on_grad(row, &gr);
                }
                row += 1;
            }
        }
        debug_assert_eq!(row, self.constraint_count());
    }

    /// Rigorous per-interval bounds at `k`, or the first constraint that is
    /// not certainly satisfied. Every value is an interval-arithmetic upper
    /// bound of the constraint over the interval's reachable set.
    ///
    /// # Errors
    /// The first family/interval whose sound upper bound is not `< 0`.
    ///
    /// # Panics
    /// If `k` is outside `[−1, 1]^n`.
    #[track_caller]
    pub fn certify(&self, k: &[f64]) -> Result<Vec<IntervalBounds>, Rejection> {
        assert!(k.iter().all(|x| (-1.0..=1.0).contains(x)), "certify: k outside [-1, 1]");
        let n_t = self.objective.plan.n_t;
        let tf = self.objective.plan.t_f;
        let dt = tf / n_t as f64;
        let mut out: Vec<IntervalBounds> = (0..n_t)
            .map(|i| IntervalBounds { t: [i as f64 * dt, (i + 1) as f64 * dt], separation: None, slip: None, tip: None, collision: None, joint_position: None, joint_velocity: None, torque: None })
            .collect();
        let raise = |slot: &mut Option<Bound>, upper: f64| {
            let u = slot.map_or(upper, |b| b.upper.max(upper));
            *slot = Some(Bound::new(u));
        };
        for c in &self.contact {
            let v = c.sound_upper(k);
            let ib = &mut out[c.interval];
            ib.t = [c.t.lo(), c.t.hi()];
            raise(&mut ib.separation, v.sep);
            raise(&mut ib.slip, v.slip);
            raise(&mut ib.tip, v.tip);
        }
        for l in &self.limits {
            let v = l.sound_upper(k);
            let ib = &mut out[l.interval];
            match l.kind {
                LimitKind::PositionUpper | LimitKind::PositionLower => raise(&mut ib.joint_position, v),
                LimitKind::Velocity => raise(&mut ib.joint_velocity, v),
                LimitKind::Torque => raise(&mut ib.torque, v),
            }
        }
        for group in &self.collision.groups {
            for con in &group.constraints {
                raise(&mut out[con.interval].collision, con.sound_upper(k));
            }
        }
        // A NaN bound is never a proof: `!(u < 0)` rejects it.
        for (i, ib) in out.iter().enumerate() {
            for (family, b) in crate::certificate::FAMILIES.iter().zip(ib.families()) {
                if let Some(b) = b {
                    if !(b.upper < 0.0) {
                        return Err(Rejection { family, interval: i, upper: b.upper });
                    }
                }
            }
        }
        Ok(out)
    }
}
