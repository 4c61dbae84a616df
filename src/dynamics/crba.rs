//! Composite-rigid-body algorithm: the joint-space mass matrix `M(q)`
//! (armature on the diagonal), for floats and intervals.
//!
//! Composite of bodies `b..` in frame `b`: mass `m`, first moment `h = Σ m_k r_k`
//! and rotational inertia `J` about the frame origin. A child composite moves
//! into the parent frame by `J ← R J Rᵀ − m' [p]×² − ([p]×[h̃]× + [h̃]×[p]×)`,
//! `h ← m' p + h̃` with `h̃ = R h'`. Column `j`: the wrench
//! `(z_j × h_j, J_j z_j)` of the composite under a unit acceleration of joint
//! `j`, carried to each parent frame `i` and projected on `z_i`.

use crate::model::{BodyParams, Model};
use crate::spatial::{MatAlgebra, Mat3};

fn child_rotation<A: MatAlgebra>(alg: &A, origin: &Mat3, rot: Option<&A::M>) -> A::M {
    let o = alg.m_const(*origin);
    match rot {
        Some(r) => alg.m_mul(&o, r),
        None => o,
    }
}

/// The mass matrix, row-major `n × n`, as a vector of rows.
///
/// # Panics
/// If `q` or `params` have the wrong length.
#[track_caller]
pub fn crba<A: MatAlgebra>(alg: &A, model: &Model, params: &[BodyParams<A>], q: &[A::S]) -> Vec<Vec<A::S>> {
    let n = model.dof();
    let bodies = n + model.has_object() as usize;
    assert_eq!(q.len(), n, "crba: q must have {n} entries");
    assert_eq!(params.len(), bodies, "crba: one parameter set per body");
    // Rotation of body b's frame in its parent's frame, and b's origin there.
    let mut rel: Vec<(A::M, crate::spatial::Vec3)> = Vec::with_capacity(bodies);
    for b in 0..bodies {
        if b < n {
            let j = &model.joints[b];
            let r = alg.rotation(j.axis, &q[b], b);
            rel.push((child_rotation(alg, &j.origin_rotation, Some(&r)), j.origin_translation));
        } else {
            let o = model.object.as_ref().expect("object");
            rel.push((child_rotation(alg, &o.rotation, None), o.translation));
        }
    }
    // Composites, last body first.
    let mut comp: Vec<Option<(A::S, A::V, A::M)>> = vec![None; bodies];
    for b in (0..bodies).rev() {
        let p = &params[b];
        let mut m = p.mass.clone();
        let mut h = alg.v_scale(&p.mass, &p.com);
        let sc = alg.skew(&p.com);
        let mut jm = alg.m_sub(&p.inertia, &alg.m_scale(&p.mass, &alg.m_mul(&sc, &sc)));
        if b + 1 < bodies {
            let (mc, hc, jc) = comp[b + 1].clone().expect("child composite");
            let (r, pp) = &rel[b + 1];
            let pv = alg.v_const(*pp);
            let ht = alg.m_vec(r, &hc);
            let sp = alg.skew(&pv);
            let sh = alg.skew(&ht);
            let rotated = alg.m_mul(&alg.m_mul(r, &jc), &alg.m_t(r));
            let shift = alg.m_add(&alg.m_scale(&mc, &alg.m_mul(&sp, &sp)), &alg.m_add(&alg.m_mul(&sp, &sh), &alg.m_mul(&sh, &sp)));
            jm = alg.m_add(&jm, &alg.m_sub(&rotated, &shift));
            h = alg.v_add(&h, &alg.v_add(&alg.v_scale(&mc, &pv), &ht));
            m = alg.s_add(&m, &mc);
        }
        comp[b] = Some((m, h, jm));
    }
    let mut mm = vec![vec![alg.s_const(0.0); n]; n];
    for j in 0..n {
        let (_, h, jm) = comp[j].as_ref().expect("composite");
        let z = alg.v_const(model.joints[j].axis);
        let mut f = alg.cross(&z, h);
        let mut mo = alg.m_vec(jm, &z);
        let diag = alg.v_dot_const(&mo, model.joints[j].axis);
        mm[j][j] = alg.s_add(&diag, &alg.s_const(model.joints[j].armature));
        for i in (0..j).rev() {
            let (r, pp) = &rel[i + 1];
            let f_up = alg.m_vec(r, &f);
            let n_up = alg.v_add(&alg.m_vec(r, &mo), &alg.cross(&alg.v_const(*pp), &f_up));
            f = f_up;
            mo = n_up;
            let v = alg.v_dot_const(&mo, model.joints[i].axis);
            mm[i][j] = v.clone();
            mm[j][i] = v;
        }
    }
    mm
}

/// Float mass matrix at the nominal parameters.
pub fn mass_matrix(model: &Model, q: &[f64]) -> Vec<Vec<f64>> {
    let alg = crate::spatial::Float;
    crba(&alg, model, &model.nominal_params(&alg), q)
}
