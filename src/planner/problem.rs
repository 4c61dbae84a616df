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
use crate::constraints::{CollisionConstraint, CollisionSet, ContactConstraint, FacetWindow, LimitConstraint, LimitKind};
use super::hlp::wrap_angle;
use crate::trajectory::{poly3, DesiredState, PlanSettings, A, B, C};
use rayon::prelude::*;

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
    /// Per swept box of `collision`, the indices of its constraints the
    /// optimiser sees, by the same test.
    pub watched_collision: Vec<Vec<usize>>,
    /// Per swept box, one facet window per collision constraint (a cache:
    /// no value depends on it).
    windows: FacetWindows,
}

/// One window per collision constraint, one lock per swept box: the
/// parallel blocks are one box each, so no two tasks wait on the same lock.
/// A clone starts with empty windows; a window meeting other facets than
/// it was filled from starts afresh, so the public fields may change.
#[derive(Debug)]
struct FacetWindows(Vec<std::sync::Mutex<Vec<FacetWindow>>>);

impl FacetWindows {
    /// Empty windows for `boxes` swept boxes (each box's are made at its
    /// first evaluation).
    fn new(boxes: usize) -> Self {
        FacetWindows((0..boxes).map(|_| std::sync::Mutex::new(Vec::new())).collect())
    }
}

impl Clone for FacetWindows {
    fn clone(&self) -> Self {
        FacetWindows::new(self.0.len())
    }
}

/// How far (m) a swept box's centre may move before its collision rows
/// rescan every facet.
const FACET_WINDOW_RADIUS: f64 = 0.005;

/// What every block evaluates at one `k`: the powers of `k` and the
/// collision set's basis monomials (each formed once, for every swept box).
struct AtK {
    pw: crate::constraints::PowTable,
    centres: Vec<f64>,
}

/// A run of consecutive rows the optimiser sees, computed together.
struct Block {
    kind: BlockKind,
    rows: std::ops::Range<usize>,
}

enum BlockKind {
    /// One interval's separation, slip and tip (index into `contact`).
    Contact(usize),
    /// Every watched limit constraint.
    Limits,
    /// One swept box's collision constraints (index into the groups).
    Collision(usize),
}

/// Gradient buffers of one task, allocated on first use.
struct Scratch {
    n: usize,
    /// Three gradient rows: a contact constraint's (the first also serves
    /// the limits), or a swept box centre's Jacobian `∂p_c/∂k`.
    rows: Option<[Vec<f64>; 3]>,
    /// One collision row's gradient.
    row: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Scratch { n, rows: None, row: Vec::new() }
    }

    fn gradients(&mut self) -> &mut [Vec<f64>; 3] {
        let n = self.n;
        self.rows.get_or_insert_with(|| std::array::from_fn(|_| vec![0.0; n]))
    }

    fn jacobian_and_row(&mut self) -> (&mut [Vec<f64>; 3], &mut [f64]) {
        self.row.resize(self.n, 0.0);
        self.gradients();
        (self.rows.as_mut().expect("made by gradients()"), &mut self.row)
    }
}

/// `data` (`width` entries per row) cut into one slice per block.
fn split_rows<'a>(mut data: &'a mut [f64], blocks: &[Block], width: usize) -> Vec<&'a mut [f64]> {
    blocks
        .iter()
        .map(|b| {
            let (head, tail) = std::mem::take(&mut data).split_at_mut(b.rows.len() * width);
            data = tail;
            head
        })
        .collect()
}

/// Torque limits are in N·m, the rest in rad or rad/s: the optimiser sees
/// torques scaled to the same order as the others for the penalty.
fn limit_scale(kind: LimitKind) -> f64 {
    if kind == LimitKind::Torque {
        0.1
    } else {
        1.0
    }
}

/// Why a candidate `k` was not certified.
#[derive(Clone, Debug, PartialEq)]
pub struct Rejection {
    pub family: &'static str,
    pub interval: usize,
    pub upper: f64,
}

/// Whether a contact constraint stays below `−solver_margin` for every `k`
/// (all three parts), so that the optimiser need not see it.
pub fn contact_never_active(c: &ContactConstraint, solver_margin: f64) -> bool {
    let v = c.upper_over_all_k();
    v.sep < -solver_margin && v.slip < -solver_margin && v.tip < -solver_margin
}

/// Whether a limit constraint's optimiser row (`limit_scale · value +
/// solver_margin`) stays below zero for every `k`: its rigorous upper bound
/// over the whole box, scaled as the row is, is below `−solver_margin`.
pub fn limit_never_active(l: &LimitConstraint, solver_margin: f64) -> bool {
    limit_scale(l.kind) * l.upper_over_all_k() < -solver_margin
}

/// Collision rows are in metres, scaled so a centimetre counts like a tenth
/// of a radian: the optimiser's row is `−COLLISION_ROW_SCALE · max excess`.
const COLLISION_ROW_SCALE: f64 = 10.0;

/// Whether a collision constraint's optimiser row stays below
/// `−solver_margin` for every `k`: its rigorous upper bound over the whole
/// box, scaled as the row is, is below it.
pub fn collision_never_active(c: &CollisionConstraint, solver_margin: f64) -> bool {
    COLLISION_ROW_SCALE * c.upper_over_all_k() < -solver_margin
}

impl PlanningProblem {
    /// The problem, with the constraints that cannot become active for any
    /// `k` left out of the optimiser's view.
    pub fn new(objective: Objective, contact: Vec<ContactConstraint>, limits: Vec<LimitConstraint>, collision: CollisionSet, solver_margin: f64) -> Self {
        let watched_contact = (0..contact.len()).filter(|&i| !contact_never_active(&contact[i], solver_margin)).collect();
        let watched_limits = (0..limits.len()).filter(|&i| !limit_never_active(&limits[i], solver_margin)).collect();
        let watched_collision: Vec<Vec<usize>> = collision.groups().iter().map(|g| (0..g.constraints.len()).filter(|&i| !collision_never_active(&g.constraints[i], solver_margin)).collect()).collect();
        let windows = FacetWindows::new(collision.groups().len());
        PlanningProblem { objective, contact, limits, collision, solver_margin, watched_contact, watched_limits, watched_collision, windows }
    }

    pub fn dof(&self) -> usize {
        self.objective.start.q.len()
    }

    /// Number of scalar constraints the optimiser sees.
    pub fn constraint_count(&self) -> usize {
        3 * self.watched_contact.len() + self.watched_limits.len() + self.watched_collision.iter().map(Vec::len).sum::<usize>()
    }

    /// Every watched constraint value (tightened by `solver_margin`) and, if
    /// asked, its gradient, in a fixed order: contact (sep, slip, tip per
    /// interval), limits, collision. `grads` is `count × n`, row-major.
    ///
    /// The rows are computed in parallel, a block (one interval's contact
    /// constraint, the limits, one swept box's collision constraints) at a
    /// time; every row is computed on its own, so the floats do not depend
    /// on the thread count.
    pub fn eval_constraints(&self, k: &[f64], values: &mut [f64], grads: Option<&mut [f64]>) {
        let n = k.len();
        let pw = crate::constraints::PowTable::new(k);
        let at = AtK { centres: self.collision.basis_values(&pw), pw };
        let blocks = self.blocks();
        let (value_parts, grad_parts) = (split_rows(values, &blocks, 1), grads.map(|g| split_rows(g, &blocks, n)));
        // One scratch per parallel task, not per block.
        match grad_parts {
            None => value_parts.into_par_iter().zip(blocks.par_iter()).for_each_init(|| Scratch::new(n), |scratch, (vals, block)| self.eval_block(block, &at, scratch, Some(vals), |_| false, |_, _| {})),
            Some(grad_parts) => value_parts.into_par_iter().zip(grad_parts).zip(blocks.par_iter()).for_each_init(
                || Scratch::new(n),
                |scratch, ((vals, gr), block)| self.eval_block(block, &at, scratch, Some(vals), |_| true, |row, g| gr[row * n..(row + 1) * n].copy_from_slice(g)),
            ),
        }
    }

    /// `out = J(k)ᵀ d`, the Jacobian of [`PlanningProblem::eval_constraints`]
    /// times `d`, computing only the rows with `d_row ≠ 0` (an augmented
    /// Lagrangian weights only the constraints near activity). The products
    /// `d_row ∇h_row` are formed in parallel, block by block, and summed in
    /// row order: the same floats as forming the whole Jacobian and summing
    /// its rows in order.
    pub fn jacobian_t_product(&self, k: &[f64], d: &[f64], out: &mut [f64]) {
        let n = k.len();
        let pw = crate::constraints::PowTable::new(k);
        let at = AtK { centres: self.collision.basis_values(&pw), pw };
        let blocks = self.blocks();
        // Each task appends its blocks' products to its own list; the lists
        // come back in block order.
        let weighted: Vec<Vec<f64>> = blocks
            .par_iter()
            .fold(
                || (Scratch::new(n), Vec::new()),
                |(mut scratch, mut products), block| {
                    if d[block.rows.clone()].iter().any(|&x| x != 0.0) {
                        let first = block.rows.start;
                        self.eval_block(block, &at, &mut scratch, None, |row| d[first + row] != 0.0, |row, g| products.extend(g.iter().map(|&x| x * d[first + row])));
                    }
                    (scratch, products)
                },
            )
            .map(|(_, products)| products)
            .collect();
        out.iter_mut().for_each(|x| *x = 0.0);
        for row in weighted.iter().flat_map(|p| p.chunks_exact(n)) {
            for (o, &x) in out.iter_mut().zip(row) {
                *o += x;
            }
        }
    }

    /// The row blocks in row order.
    fn blocks(&self) -> Vec<Block> {
        let mut out = Vec::with_capacity(self.watched_contact.len() + 1 + self.collision.groups().len());
        let mut row = 0;
        for &i in &self.watched_contact {
            out.push(Block { kind: BlockKind::Contact(i), rows: row..row + 3 });
            row += 3;
        }
        out.push(Block { kind: BlockKind::Limits, rows: row..row + self.watched_limits.len() });
        row += self.watched_limits.len();
        for (g, watched) in self.watched_collision.iter().enumerate().filter(|(_, w)| !w.is_empty()) {
            out.push(Block { kind: BlockKind::Collision(g), rows: row..row + watched.len() });
            row += watched.len();
        }
        debug_assert_eq!(row, self.constraint_count());
        out
    }

    /// One block's rows (numbered from 0 within the block): values into
    /// `values` if given, and the gradient of every row that `wants`, in
    /// row order, to `on_grad`.
    fn eval_block(&self, block: &Block, at: &AtK, scratch: &mut Scratch, mut values: Option<&mut [f64]>, wants: impl Fn(usize) -> bool, mut on_grad: impl FnMut(usize, &[f64])) {
        let (m, pw) = (self.solver_margin, &at.pw);
        match block.kind {
            BlockKind::Contact(i) => {
                let want: [bool; 3] = std::array::from_fn(&wants);
                let mut cg = want.iter().any(|&w| w).then(|| scratch.gradients());
                let v = self.contact[i].eval_pw_rows(pw, cg.as_deref_mut(), want);
                for (r, x) in [v.sep, v.slip, v.tip].into_iter().enumerate() {
                    if let Some(vals) = values.as_deref_mut() {
                        vals[r] = x + m;
                    }
                    if let Some(cg) = cg.as_deref().filter(|_| want[r]) {
                        on_grad(r, &cg[r]);
                    }
                }
            }
            BlockKind::Limits => {
                for (r, l) in self.watched_limits.iter().map(|&i| &self.limits[i]).enumerate() {
                    let want = wants(r);
                    if values.is_none() && !want {
                        continue;
                    }
                    let mut lg = want.then(|| &mut scratch.gradients()[0]);
                    let v = l.eval_pw(pw, lg.as_deref_mut().map(|g| &mut g[..]));
                    let scale = limit_scale(l.kind);
                    if let Some(vals) = values.as_deref_mut() {
                        vals[r] = scale * v + m;
                    }
                    if let Some(lg) = lg {
                        lg.iter_mut().for_each(|g| *g *= scale);
                        on_grad(r, lg);
                    }
                }
            }
            BlockKind::Collision(g) => {
                let (group, watched) = (&self.collision.groups()[g], &self.watched_collision[g]);
                let any = (0..watched.len()).any(&wants);
                // The swept box's centre and its Jacobian, once per box.
                let p: [f64; 3] = group.centre_at(&at.centres);
                let (jc, gr) = if any {
                    let (jc, gr) = scratch.jacobian_and_row();
                    for (c, row) in jc.iter_mut().enumerate() {
                        row.iter_mut().for_each(|x| *x = 0.0);
                        group.centre[c].add_grad_pw(pw, 1.0, row);
                    }
                    (Some(&*jc), gr)
                } else {
                    (None, &mut [][..])
                };
                // A collision set replaced after construction may have more boxes.
                let (mut guard, mut unshared) = (self.windows.0.get(g).map(|w| w.lock().unwrap_or_else(std::sync::PoisonError::into_inner)), Vec::new());
                let windows: &mut Vec<FacetWindow> = guard.as_deref_mut().unwrap_or(&mut unshared);
                windows.resize(group.constraints.len(), FacetWindow::new(FACET_WINDOW_RADIUS));
                for (r, &i) in watched.iter().enumerate() {
                    let con = &group.constraints[i];
                    let want = wants(r);
                    if values.is_none() && !want {
                        continue;
                    }
                    let rel: [f64; 3] = std::array::from_fn(|c| p[c] - con.obstacle_center[c]);
                    let (best, dir) = con.active_facet_windowed(&rel, &mut windows[i]);
                    if let Some(vals) = values.as_deref_mut() {
                        vals[r] = -COLLISION_ROW_SCALE * best + m;
                    }
                    if let Some(jc) = jc.filter(|_| want) {
                        for (j, out) in gr.iter_mut().enumerate() {
                            *out = -COLLISION_ROW_SCALE * (dir[0] * jc[0][j] + dir[1] * jc[1][j] + dir[2] * jc[2][j]);
                        }
                        on_grad(r, gr);
                    }
                }
            }
        }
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
        // The bounds are evaluated in parallel, then folded in order.
        let contact: Vec<_> = self.contact.par_iter().map(|c| c.sound_upper(k)).collect();
        let collision: Vec<Vec<f64>> = self.collision.groups().par_iter().map(|g| g.constraints.iter().map(|con| con.sound_upper(k)).collect()).collect();
        for (c, v) in self.contact.iter().zip(contact) {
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
        for (group, uppers) in self.collision.groups().iter().zip(collision) {
            for (con, u) in group.constraints.iter().zip(uppers) {
                raise(&mut out[con.interval].collision, u);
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
