//! Building a [`Model`] from URDF text: validation, the serial chain of
//! revolute joints, merging fixed-joint subtrees into their parent body, and
//! the object on its fixed contact joint.

use super::extras::{BodyUncertainty, Extras};
use super::model::*;
use crate::error::{Error, Result};
use crate::interval::{IMat3, IVec3, Interval};
use crate::spatial::{mat_mul, mat_t, mat_vec, rpy_to_matrix, Mat3, Vec3, IDENTITY};
use std::collections::HashMap;

/// Options for [`load_urdf`].
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// The object link (default: `extras.object_link`, else the child of the
    /// joint named `contact_joint`, else no object).
    pub object_link: Option<String>,
    /// Motor armature per joint (overrides the extras).
    pub armature: Option<Vec<f64>>,
    pub extras: Extras,
}

#[derive(Clone, Copy)]
struct Frame {
    r: Mat3,
    p: Vec3,
}

impl Frame {
    const ID: Frame = Frame { r: IDENTITY, p: [0.0; 3] };
    fn then(&self, o: &Frame) -> Frame {
        let rp = mat_vec(&self.r, &o.p);
        Frame { r: mat_mul(&self.r, &o.r), p: [rp[0] + self.p[0], rp[1] + self.p[1], rp[2] + self.p[2]] }
    }
}

fn pose(p: &urdf_rs::Pose) -> Frame {
    Frame { r: rpy_to_matrix(p.rpy.0), p: p.xyz.0 }
}

/// A link's inertia as (mass, com, inertia about com) in the frame `f`.
fn inertial_in(link: &urdf_rs::Link, f: &Frame) -> Inertial {
    let i = &link.inertial;
    let io = pose(&i.origin);
    let fi = f.then(&io);
    let t = &i.inertia;
    let local = [[t.ixx, t.ixy, t.ixz], [t.ixy, t.iyy, t.iyz], [t.ixz, t.iyz, t.izz]];
    Inertial { mass: i.mass.value, com: fi.p, inertia: mat_mul(&mat_mul(&fi.r, &local), &mat_t(&fi.r)) }
}

/// Combine rigid bodies expressed in one frame (parallel-axis theorem).
fn combine(parts: &[Inertial]) -> Inertial {
    let m: f64 = parts.iter().map(|p| p.mass).sum();
    if m == 0.0 {
        return Inertial::ZERO;
    }
    let com: Vec3 = std::array::from_fn(|k| parts.iter().map(|p| p.mass * p.com[k]).sum::<f64>() / m);
    let mut inertia = [[0.0; 3]; 3];
    for p in parts {
        let d = [p.com[0] - com[0], p.com[1] - com[1], p.com[2] - com[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                inertia[a][b] += p.inertia[a][b] + p.mass * (dd * delta - d[a] * d[b]);
            }
        }
    }
    Inertial { mass: m, com, inertia }
}

fn check_inertial(link: &urdf_rs::Link, source: &str) -> Result<()> {
    let i = &link.inertial;
    let t = &i.inertia;
    let nums = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz, i.origin.xyz.0[0], i.origin.xyz.0[1], i.origin.xyz.0[2], i.origin.rpy.0[0], i.origin.rpy.0[1], i.origin.rpy.0[2]];
    let bad = |why: String| Err(Error::input(format!("{source}: link '{}' <inertial>: {why}", link.name)));
    if nums.iter().any(|x| !x.is_finite()) {
        return bad("a value is not a finite number".into());
    }
    if i.mass.value < 0.0 {
        return bad(format!("negative mass {}", i.mass.value));
    }
    // Positive semidefinite ⇔ all principal minors ≥ 0 (with a rounding tolerance).
    let m = [[t.ixx, t.ixy, t.ixz], [t.ixy, t.iyy, t.iyz], [t.ixz, t.iyz, t.izz]];
    let scale = t.ixx.abs().max(t.iyy.abs()).max(t.izz.abs()).max(f64::MIN_POSITIVE);
    let tol = 1e-12;
    let d1 = [t.ixx, t.iyy, t.izz];
    let d2 = [t.ixx * t.iyy - t.ixy * t.ixy, t.ixx * t.izz - t.ixz * t.ixz, t.iyy * t.izz - t.iyz * t.iyz];
    let d3 = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if d1.iter().any(|&x| x < -tol * scale) || d2.iter().any(|&x| x < -tol * scale * scale) || d3 < -tol * scale * scale * scale {
        return bad("inertia matrix is not positive semidefinite".into());
    }
    Ok(())
}

fn uncertainty_box(i: &Inertial, u: BodyUncertainty) -> InertialBox {
    let rel = |x: f64, d: f64| {
        let (a, b) = (x * (1.0 - d), x * (1.0 + d));
        // Widen by the rounding of the two products.
        Interval::new(a.min(b).next_down(), a.max(b).next_up()).expect("finite parameter")
    };
    InertialBox {
        mass: rel(i.mass, u.mass),
        com: IVec3(i.com.map(|c| if u.com == 0.0 { Interval::point(c) } else { Interval::centered(c, u.com) })),
        inertia: IMat3(i.inertia.map(|row| row.map(|x| rel(x, u.inertia)))),
    }
}

/// Build and validate a model from URDF text. `source` names the file in messages.
///
/// # Errors
/// `Input` for malformed URDF, bad inertials, unsupported joint types,
/// branching chains, a missing object link, or extras of the wrong length.
pub fn load_urdf(text: &str, source: &str, opts: &LoadOptions) -> Result<Model> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| Error::input(format!("{source}: malformed URDF: {}", first_line(&e.to_string()))))?;
    let err = |what: String| Error::input(format!("{source}: {what}"));
    let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    if links.len() != robot.links.len() {
        return Err(err("two links share a name".into()));
    }
    for l in &robot.links {
        check_inertial(l, source)?;
    }
    let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        use urdf_rs::JointType::*;
        match j.joint_type {
            Revolute | Continuous | Fixed => {}
            ref t => return Err(err(format!("joint '{}': unsupported joint type {t:?} (only revolute, continuous and fixed)", j.name))),
        }
        for (what, l) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(l.as_str()) {
                return Err(err(format!("joint '{}': {what} link '{l}' does not exist", j.name)));
            }
        }
        let o = &j.origin;
        if !o.xyz.0.iter().chain(o.rpy.0.iter()).all(|x| x.is_finite()) {
            return Err(err(format!("joint '{}' <origin>: a value is not a finite number", j.name)));
        }
        if parent_of.insert(j.child.link.as_str(), j).is_some() {
            return Err(err(format!("link '{}' has two parent joints", j.child.link)));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let roots: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).filter(|n| !parent_of.contains_key(n)).collect();
    if roots.len() != 1 {
        return Err(err(format!("expected one root link, found {}: {:?}", roots.len(), roots)));
    }
    let object_link: Option<String> = match (&opts.object_link, &opts.extras.object_link) {
        (Some(o), _) | (None, Some(o)) => {
            if !links.contains_key(o.as_str()) {
                return Err(err(format!("object link '{o}' does not exist")));
            }
            Some(o.clone())
        }
        (None, None) => robot.joints.iter().find(|j| j.name == "contact_joint").map(|j| j.child.link.clone()),
    };
    if let Some(o) = &object_link {
        match parent_of.get(o.as_str()) {
            Some(j) if j.joint_type == urdf_rs::JointType::Fixed => {}
            Some(j) => return Err(err(format!("object link '{o}': its joint '{}' must be fixed", j.name))),
            None => return Err(err(format!("object link '{o}' is the root link"))),
        }
    }

    // Walk the chain. For the current body: collect merged inertials of its
    // fixed subtree, the (single) movable joint leaving it, and the object.
    struct Found<'a> {
        parts: Vec<Inertial>,
        /// Every link of the subtree and its frame in the body's frame.
        frames: Vec<(&'a str, Frame)>,
        movable: Vec<(&'a urdf_rs::Joint, Frame)>,
        object: Option<(&'a urdf_rs::Joint, Frame)>,
    }
    fn explore<'a>(link: &'a str, f: Frame, children: &HashMap<&str, Vec<&'a urdf_rs::Joint>>, links: &HashMap<&str, &'a urdf_rs::Link>, object: Option<&str>, out: &mut Found<'a>) {
        out.parts.push(inertial_in(links[link], &f));
        out.frames.push((link, f));
        for j in children.get(link).map(|v| v.as_slice()).unwrap_or(&[]) {
            let fj = f.then(&pose(&j.origin));
            if j.joint_type != urdf_rs::JointType::Fixed {
                out.movable.push((j, fj));
            } else if Some(j.child.link.as_str()) == object {
                out.object = Some((j, fj));
            } else {
                explore(&j.child.link, fj, children, links, object, out);
            }
        }
    }

    let ex = &opts.extras;
    let uncertainty_for = |name: &str| -> BodyUncertainty {
        let u = ex.uncertainty.as_ref();
        u.and_then(|u| u.bodies.get(name).copied()).or_else(|| u.and_then(|u| u.default)).unwrap_or_default()
    };
    let mut joints = Vec::new();
    let mut object = None;
    let mut current = roots[0];
    let mut pending: Option<(&urdf_rs::Joint, Frame)> = None;
    // Link → (the body it was merged into, its frame in that body's frame).
    let mut merged: HashMap<&str, (&str, Frame)> = HashMap::new();
    loop {
        let mut found = Found { parts: Vec::new(), frames: Vec::new(), movable: Vec::new(), object: None };
        explore(current, Frame::ID, &children, &links, object_link.as_deref(), &mut found);
        for (link, f) in &found.frames {
            merged.insert(link, (current, *f));
        }
        if found.movable.len() > 1 {
            let names: Vec<&str> = found.movable.iter().map(|(j, _)| j.name.as_str()).collect();
            return Err(err(format!("branching tree: link '{current}' leads to several moving joints {names:?}; only serial chains are supported")));
        }
        if let Some((j, f)) = pending.take() {
            let inertial = combine(&found.parts);
            let axis = j.axis.xyz.0;
            let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            if !(norm.is_finite() && norm > 1e-9) {
                return Err(err(format!("joint '{}' <axis>: {axis:?} is not a valid direction", j.name)));
            }
            let position_limit = match j.joint_type {
                urdf_rs::JointType::Continuous => None,
                _ => {
                    let (lo, hi) = (j.limit.lower, j.limit.upper);
                    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                        return Err(err(format!("joint '{}' <limit>: lower {lo} must be below upper {hi}", j.name)));
                    }
                    Some((lo, hi))
                }
            };
            let k = joints.len();
            let pick = |v: &Option<Vec<f64>>, default: f64| v.as_ref().and_then(|v| v.get(k).copied()).unwrap_or(default);
            let velocity_limit = pick(&ex.velocity_limits, j.limit.velocity);
            if !(velocity_limit.is_finite() && velocity_limit > 0.0) {
                return Err(err(format!("joint '{}' <limit>: velocity limit {velocity_limit} must be positive", j.name)));
            }
            let damping = pick(&ex.damping, j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0));
            joints.push(Joint {
                name: j.name.clone(),
                body_name: j.child.link.clone(),
                origin_rotation: f.r,
                origin_translation: f.p,
                axis: axis.map(|a| a / norm),
                position_limit,
                velocity_limit,
                torque_limit: pick(&ex.torque_limits, j.limit.effort),
                armature: pick(&ex.armature, 0.0),
                damping,
                uncertainty: uncertainty_box(&inertial, uncertainty_for(&j.child.link)),
                inertial,
            });
        }
        if let Some((j, f)) = found.object {
            if !found.movable.is_empty() {
                return Err(err(format!("object link '{}' must hang below the last moving joint", j.child.link)));
            }
            let mut ofound = Found { parts: Vec::new(), frames: Vec::new(), movable: Vec::new(), object: None };
            explore(&j.child.link, Frame::ID, &children, &links, None, &mut ofound);
            for (link, f) in &ofound.frames {
                merged.insert(link, (j.child.link.as_str(), *f));
            }
            if !ofound.movable.is_empty() {
                return Err(err(format!("object link '{}' has moving joints below it", j.child.link)));
            }
            let inertial = combine(&ofound.parts);
            object = Some(Object {
                link_name: j.child.link.clone(),
                joint_name: j.name.clone(),
                rotation: f.r,
                translation: f.p,
                uncertainty: uncertainty_box(&inertial, uncertainty_for(&j.child.link)),
                inertial,
            });
        }
        match found.movable.pop() {
            Some((j, f)) => {
                current = j.child.link.as_str();
                pending = Some((j, f));
            }
            None => break,
        }
    }
    if joints.is_empty() {
        return Err(err("the model has no revolute or continuous joint".into()));
    }
    let n = joints.len();
    if let Some(a) = &opts.armature {
        if a.len() != n {
            return Err(Error::input(format!("--armature: {} values given, the model has {n} joints", a.len())));
        }
        if let Some(x) = a.iter().find(|x| !x.is_finite() || **x < 0.0) {
            return Err(Error::input(format!("--armature: {x} must be a finite non-negative number")));
        }
        for (j, &x) in joints.iter_mut().zip(a) {
            j.armature = x;
        }
    }
    for (name, v) in [("armature", &ex.armature), ("damping", &ex.damping), ("velocity_limits", &ex.velocity_limits), ("torque_limits", &ex.torque_limits)] {
        if let Some(v) = v {
            if v.len() != n {
                return Err(err(format!("field '{name}': {} values, the model has {n} joints", v.len())));
            }
        }
    }
    let mut collision_boxes = Vec::new();
    for (link, b) in &ex.collision_boxes {
        if !links.contains_key(link.as_str()) {
            return Err(err(format!("field 'collision_boxes.{link}': no such link")));
        }
        // A box on a link merged into its parent body (fixed joint) is
        // re-expressed in that body's frame, which is the frame the
        // kinematics know: centre moved, half-extents of the axis-aligned
        // box enclosing the rotated one (exact for axis permutations).
        match merged.get(link.as_str()) {
            Some((body, f)) if *body != link.as_str() => {
                let c = mat_vec(&f.r, &b.center);
                let center = [f.p[0] + c[0], f.p[1] + c[1], f.p[2] + c[2]];
                let half_extents = std::array::from_fn(|i| (0..3).map(|k| f.r[i][k].abs() * b.half_extents[k]).sum());
                collision_boxes.push(CollisionBox { link: body.to_string(), center, half_extents });
            }
            _ => collision_boxes.push(CollisionBox { link: link.clone(), center: b.center, half_extents: b.half_extents }),
        }
    }
    let contact = ex
        .contact
        .map(|c| Contact {
            mu_s: Interval::new(c.mu_s[0], c.mu_s[1]).expect("validated"),
            patch_radius: Interval::new(c.patch_radius[0], c.patch_radius[1]).expect("validated"),
        })
        .unwrap_or_default();
    Ok(Model {
        name: robot.name.clone(),
        source: source.to_string(),
        base_link: roots[0].to_string(),
        joints,
        object,
        contact,
        collision_boxes,
        gravity: [0.0, 0.0, 9.81],
    })
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").to_string()
}
