//! The modified recursive Newton–Euler algorithm (MATH §6, WAITR Alg. 1),
//! written once for every [`Algebra`]: floats, intervals, PZs.
//!
//! With `q̇_a = q̇` and `q̈_a = q̈` it is the ordinary RNEA,
//! `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)`; with the auxiliary signals it is the
//! passivity form `M q̈_a + C(q, q̇) q̇_a + G` whose `Ṁ − 2C` is skew-symmetric.
//! The backward pass also yields the wrench at the object's fixed joint: the
//! force and moment the tray exerts on the object, in the contact frame,
//! moment about the contact-frame origin.

use crate::model::{BodyParams, Model};
use crate::spatial::{Algebra, Mat3, Vec3};

/// Joint-space inputs of one RNEA evaluation.
#[derive(Clone, Copy, Debug)]
pub struct RneaInput<'a, S> {
    pub q: &'a [S],
    pub qd: &'a [S],
    /// Auxiliary velocity `q̇_a` (`None`: equal to `q̇`).
    pub qd_aux: Option<&'a [S]>,
    /// Acceleration `q̈` or auxiliary acceleration `q̈_a`.
    pub qdd: &'a [S],
    /// Include gravity (false gives `M q̈ + C q̇` only).
    pub gravity: bool,
}

/// Output: joint torques and, when the model has an object, the contact wrench.
#[derive(Clone, Debug)]
pub struct RneaOutput<A: Algebra> {
    pub tau: Vec<A::S>,
    /// `(force, moment)` on the object in the contact frame.
    pub contact: Option<(A::V, A::V)>,
}

/// Motion of the previous body in the forward pass.
struct Motion<A: Algebra> {
    omega: A::V,
    /// `None` without auxiliary signals, where `ω_a = ω` (not copied).
    omega_aux: Option<A::V>,
    omega_dot: A::V,
    accel: A::V,
}

/// Child-frame expression of a parent-frame vector across joint `(O, Rot)`:
/// `v_child = Rotᵀ Oᵀ v`.
fn to_child<A: Algebra>(alg: &A, origin: &Mat3, rot: Option<&A::M>, v: &A::V) -> A::V {
    let w = alg.const_mt_vec(origin, v);
    match rot {
        Some(r) => alg.mt_vec(r, &w),
        None => w,
    }
}

fn to_parent<A: Algebra>(alg: &A, origin: &Mat3, rot: Option<&A::M>, v: &A::V) -> A::V {
    let w = match rot {
        Some(r) => alg.m_vec(r, v),
        None => v.clone(),
    };
    alg.const_m_vec(origin, &w)
}

/// Rotations of every body's joint and, per parameter set, the Newton–Euler
/// force and moment of every body (forward pass).
struct Forward<A: Algebra> {
    rots: Vec<Option<A::M>>,
    /// Per parameter set, per body; `None` where not requested.
    forces: Vec<Vec<Option<(A::V, A::V)>>>,
}

#[track_caller]
/// The kinematics once, the forces for each of `sets` (the kinematics do not
/// depend on the inertial parameters). `all_forces = false` computes the
/// Newton–Euler force and moment of the last body only (the object), which is
/// all [`object_wrench`] needs.
fn forward_pass<A: Algebra>(alg: &A, model: &Model, sets: &[&[BodyParams<A>]], input: &RneaInput<'_, A::S>, all_forces: bool) -> Forward<A> {
    let n = model.dof();
    let bodies = n + model.has_object() as usize;
    assert!(input.q.len() == n && input.qd.len() == n && input.qdd.len() == n, "rnea: joint vectors must have {n} entries");
    assert!(input.qd_aux.is_none_or(|v| v.len() == n), "rnea: q̇_a must have {n} entries");
    assert!(sets.iter().all(|params| params.len() == bodies), "rnea: one parameter set per body");
    let qd_aux = input.qd_aux.unwrap_or(input.qd);
    let same_aux = input.qd_aux.is_none();

    let zero = alg.v_const([0.0; 3]);
    let g = if input.gravity { model.gravity } else { [0.0; 3] };
    let mut prev = Motion::<A> { omega: zero.clone(), omega_aux: (!same_aux).then(|| zero.clone()), omega_dot: zero, accel: alg.v_const(g) };
    let mut rots: Vec<Option<A::M>> = Vec::with_capacity(bodies);
    let mut forces: Vec<Vec<Option<(A::V, A::V)>>> = sets.iter().map(|_| Vec::with_capacity(bodies)).collect();

    // Per body: its joint's constant origin (R, p), the rotation (None for
    // the fixed object joint), the axis and the joint rates.
    for b in 0..bodies {
        let (origin, p, axis): (&Mat3, Vec3, Option<Vec3>) = if b < n {
            let j = &model.joints[b];
            (&j.origin_rotation, j.origin_translation, Some(j.axis))
        } else {
            let o = model.object.as_ref().expect("object body");
            (&o.rotation, o.translation, None)
        };
        let rot = axis.map(|a| alg.rotation(a, &input.q[b], b));
        let pv = alg.v_const(p);
        // Linear acceleration of this frame's origin (parent's angular terms).
        let parent_lin = alg.v_add(
            &alg.v_add(&prev.accel, &alg.cross(&prev.omega_dot, &pv)),
            &alg.cross(&prev.omega, &alg.cross(prev.omega_aux.as_ref().unwrap_or(&prev.omega), &pv)),
        );
        let accel = to_child(alg, origin, rot.as_ref(), &parent_lin);
        let w_in = to_child(alg, origin, rot.as_ref(), &prev.omega);
        // Without auxiliary signals ω_a = ω: the same value, computed once.
        let wa_in = prev.omega_aux.as_ref().map(|wa| to_child(alg, origin, rot.as_ref(), wa));
        let wd_in = to_child(alg, origin, rot.as_ref(), &prev.omega_dot);
        let (omega, omega_aux, omega_dot) = match axis {
            Some(z) => {
                let qd_z = alg.s_times_const_v(&input.qd[b], z);
                let omega = alg.v_add(&w_in, &qd_z);
                let omega_aux = wa_in.as_ref().map(|wa| alg.v_add(wa, &alg.s_times_const_v(&qd_aux[b], z)));
                let omega_dot = alg.v_add(&alg.v_add(&wd_in, &alg.cross(wa_in.as_ref().unwrap_or(&w_in), &qd_z)), &alg.s_times_const_v(&input.qdd[b], z));
                (omega, omega_aux, omega_dot)
            }
            None => (w_in, wa_in, wd_in),
        };
        let wa = omega_aux.as_ref().unwrap_or(&omega);
        for (params, out) in sets.iter().zip(&mut forces) {
            let par = &params[b];
            if all_forces || b + 1 == bodies {
                let accel_com = alg.v_add(
                    &alg.v_add(&accel, &alg.cross(&omega_dot, &par.com)),
                    &alg.cross(&omega, &alg.cross(wa, &par.com)),
                );
                let force = alg.v_scale(&par.mass, &accel_com);
                let moment = alg.v_add(&alg.m_vec(&par.inertia, &omega_dot), &alg.cross(wa, &alg.m_vec(&par.inertia, &omega)));
                out.push(Some((force, moment)));
            } else {
                out.push(None);
            }
        }
        rots.push(rot);
        prev = Motion { omega, omega_aux, omega_dot, accel };
    }

    Forward { rots, forces }
}

/// Evaluate the modified RNEA.
///
/// # Panics
/// If a joint vector's length differs from `model.dof()` or `params` does
/// not have one entry per body (arm links, then the object if present).
#[track_caller]
pub fn rnea<A: Algebra>(alg: &A, model: &Model, params: &[BodyParams<A>], input: &RneaInput<'_, A::S>) -> RneaOutput<A> {
    let Forward { rots, mut forces } = forward_pass(alg, model, &[params], input, true);
    backward_pass(alg, model, params, &rots, &forces.remove(0), input)
}

/// [`rnea`] at one input for several `(model, parameters)` runs whose models
/// have the same kinematics (they may differ in armature and damping): the
/// forward kinematics are computed once, so each output is, bit for bit, what
/// [`rnea`] gives for that run alone.
///
/// # Panics
/// As [`rnea`], if `runs` is empty, or if two models differ in a joint's
/// origin or axis, the object's transform or gravity.
#[track_caller]
pub fn rnea_shared_kinematics<A: Algebra>(alg: &A, runs: &[(&Model, &[BodyParams<A>])], input: &RneaInput<'_, A::S>) -> Vec<RneaOutput<A>> {
    let first = runs.first().expect("rnea_shared_kinematics: at least one run").0;
    // Bit patterns, not values: a −0 for a +0 could change a signed zero.
    let v = |a: &Vec3, b: &Vec3| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    let m = |a: &Mat3, b: &Mat3| a.iter().zip(b).all(|(x, y)| v(x, y));
    let same_kinematics = |model: &Model| {
        v(&model.gravity, &first.gravity)
            && model.joints.len() == first.joints.len()
            && model.joints.iter().zip(&first.joints).all(|(a, b)| m(&a.origin_rotation, &b.origin_rotation) && v(&a.origin_translation, &b.origin_translation) && v(&a.axis, &b.axis))
            && match (&model.object, &first.object) {
                (Some(a), Some(b)) => m(&a.rotation, &b.rotation) && v(&a.translation, &b.translation),
                (None, None) => true,
                _ => false,
            }
    };
    assert!(runs.iter().all(|(m, _)| same_kinematics(m)), "rnea_shared_kinematics: the models' kinematics differ");
    let sets: Vec<&[BodyParams<A>]> = runs.iter().map(|(_, p)| *p).collect();
    let Forward { rots, forces } = forward_pass(alg, first, &sets, input, true);
    runs.iter().zip(&forces).map(|((model, params), f)| backward_pass(alg, model, params, &rots, f, input)).collect()
}

/// The backward pass of [`rnea`] from the forward pass's rotations and forces.
fn backward_pass<A: Algebra>(alg: &A, model: &Model, params: &[BodyParams<A>], rots: &[Option<A::M>], forces: &[Option<(A::V, A::V)>], input: &RneaInput<'_, A::S>) -> RneaOutput<A> {
    let n = model.dof();
    let bodies = n + model.has_object() as usize;
    let mut tau = vec![alg.s_const(0.0); n];
    let mut f_child: Option<A::V> = None;
    let mut n_child: Option<A::V> = None;
    let mut contact = None;
    for b in (0..bodies).rev() {
        let par = &params[b];
        let (ff, nn) = forces[b].as_ref().expect("all forces computed");
        let mut f = ff.clone();
        let mut m = alg.v_add(&alg.cross(&par.com, ff), nn);
        if let (Some(fc), Some(nc)) = (&f_child, &n_child) {
            // Child frame b+1 → frame b.
            let (origin, p) = if b + 1 < n {
                (&model.joints[b + 1].origin_rotation, model.joints[b + 1].origin_translation)
            } else {
                let o = model.object.as_ref().expect("object");
                (&o.rotation, o.translation)
            };
            let rot = rots[b + 1].as_ref();
            let fc_here = to_parent(alg, origin, rot, fc);
            let nc_here = to_parent(alg, origin, rot, nc);
            m = alg.v_add(&alg.v_add(&m, &nc_here), &alg.cross(&alg.v_const(p), &fc_here));
            f = alg.v_add(&f, &fc_here);
        }
        if b < n {
            let j = &model.joints[b];
            let mut t = alg.v_dot_const(&m, j.axis);
            if j.armature != 0.0 {
                t = alg.s_add(&t, &alg.s_scale(&input.qdd[b], j.armature));
            }
            if j.damping != 0.0 {
                t = alg.s_add(&t, &alg.s_scale(&input.qd[b], j.damping));
            }
            tau[b] = t;
        } else {
            contact = Some((f.clone(), m.clone()));
        }
        f_child = Some(f);
        n_child = Some(m);
    }
    RneaOutput { tau, contact }
}

/// Only the contact wrench `(force, moment)` on the object (forward pass and
/// the object's own Newton–Euler equation; no backward pass over the arm).
///
/// # Panics
/// If the model has no object, or as [`rnea`].
#[track_caller]
pub fn object_wrench<A: Algebra>(alg: &A, model: &Model, params: &[BodyParams<A>], input: &RneaInput<'_, A::S>) -> (A::V, A::V) {
    object_wrench_and_rotations(alg, model, params, input).0
}

/// [`object_wrench`] and the joint rotations `Rot_j(q_j)` it computed on the
/// way (one per joint), for callers that need the kinematics too.
///
/// # Panics
/// As [`object_wrench`].
#[track_caller]
pub fn object_wrench_and_rotations<A: Algebra>(alg: &A, model: &Model, params: &[BodyParams<A>], input: &RneaInput<'_, A::S>) -> ((A::V, A::V), Vec<A::M>) {
    assert!(model.has_object(), "object_wrench: the model has no object");
    let Forward { forces, rots } = forward_pass(alg, model, &[params], input, false);
    let (f, nn) = forces[0].last().and_then(|x| x.as_ref()).expect("object body");
    let c = &params.last().expect("object parameters").com;
    let wrench = (f.clone(), alg.v_add(&alg.cross(c, f), nn));
    (wrench, rots.into_iter().flatten().collect())
}
