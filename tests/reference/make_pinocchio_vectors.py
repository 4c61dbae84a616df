"""Pinocchio reference vectors for waitr's dynamics tests.

usage (from the repository root; needs Pinocchio = PyPI package `pin`, tested with 4.1.0,
and the shared reference folder at ../shared/reference, or set WAITR_REFERENCE_DIR):

    pip install pin==4.1.0
    python3 tests/reference/make_pinocchio_vectors.py [--out tests/data/pinocchio_reference.json]

What it does
  For every case (a model file, with or without motor armature) and every state of a fixed,
  seeded list of states, it records Pinocchio's
    tau      = rnea(q, qd, qdd)                  (armature included: + armature .* qdd)
    gravity  = computeGeneralizedGravity(q)
    nle      = nonLinearEffects(q, qd)           (Coriolis/centrifugal + gravity)
    M        = crba(q), symmetrised, full 7x7    (armature on the diagonal)
  and, for models with a `contact_joint` frame, the contact wrench (see below) and the
  world pose of that frame.  The reference values are computed from the ORIGINAL published
  URDFs (Kinova's ros_kortex file, the WAITR reference simulation model) and from the
  project's built-in model; `model_file` of each case names the project file the Rust test
  should load (our own transcriptions of the originals, checked by check_transcriptions.py).

Conventions
  * One angle per joint, joint_1 .. joint_7 (rad, rad/s, rad/s^2).  URDF `continuous` joints
    are 2-coordinate joints in Pinocchio (cos, sin); `theta_to_q` does the mapping.
  * SI units (N m, N, kg m^2); gravity (0, 0, -9.81) m/s^2 in the base frame.
  * contact wrench: force and moment that the parent body (tray) exerts on the object (the
    child link of the fixed joint `contact_joint`), expressed in the contact_joint frame, the
    moment taken about that frame's origin.  Pinocchio: computeSupportedForceByFrame on the
    FIXED_JOINT frame `contact_joint`, after rnea (child forces) and forwardKinematics
    (placements, frame velocity and acceleration).
"""
import argparse
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
REF_DIR = os.environ.get("WAITR_REFERENCE_DIR",
                         os.path.normpath(os.path.join(REPO, "..", "shared", "reference")))

GRAVITY = [0.0, 0.0, -9.81]
SEED = 20240611
JOINTS = ["joint_%d" % k for k in range(1, 8)]
# identified motor inertias (kg m^2) used by WAITR's controller, joints 1..7
ARMATURE = [8.03, 11.9962024615303644, 9.0025427861751517, 11.5806439316706360,
            8.4665040917914123, 8.8537069373742430, 8.8587303664685315]
# position limits WAITR plans with (joints 2, 4, 6); the other joints are continuous
LIMITS = {"joint_2": 2.41, "joint_4": 2.66, "joint_6": 2.23}
CONTACT_FRAME = "contact_joint"
POSE_FRAMES = ["end_effector_link", CONTACT_FRAME]

# (name, file Pinocchio loads for the reference values, file the Rust test loads)
MODELS = [
    ("kinova_gen3_arm", os.path.join(REF_DIR, "ros_kortex", "GEN3-7DOF-VISION_ARM_URDF_V12.urdf"),
     "tests/data/models/kinova_gen3_arm.urdf"),
    ("waitr_sim", os.path.join(REF_DIR, "waitr-dev", "Kinova_Grasp_URDF.urdf"),
     "tests/data/models/waitr_sim.urdf"),
    ("builtin", os.path.join(REPO, "src", "model", "builtin", "kinova_gen3_tray.urdf"),
     "src/model/builtin/kinova_gen3_tray.urdf"),
]


# ------------------------------------------------------------------------------------------
# model helpers

def load_model(path, armature=None):
    model = pin.buildModelFromUrdf(path)
    model.gravity.linear = np.array(GRAVITY)
    assert model.nv == 7, (path, model.nv)
    arm = np.zeros(model.nv)
    if armature is not None:
        for name, value in zip(JOINTS, armature):
            arm[model.joints[model.getJointId(name)].idx_v] = value
    model.armature = arm
    return model


def theta_to_q(model, theta):
    """One angle per joint (joint_1..joint_7) -> Pinocchio configuration vector."""
    q = np.zeros(model.nq)
    for name, th in zip(JOINTS, theta):
        jm = model.joints[model.getJointId(name)]
        if jm.nq == 1:            # revolute (bounded) joint
            q[jm.idx_q] = th
        elif jm.nq == 2:          # continuous joint: unit complex number (cos, sin)
            q[jm.idx_q] = np.cos(th)
            q[jm.idx_q + 1] = np.sin(th)
        else:
            raise ValueError("%s: unexpected joint %s" % (name, jm.shortname()))
    return q


def theta_to_v(model, x):
    """Velocities / accelerations per joint name -> Pinocchio tangent vector (same order here)."""
    v = np.zeros(model.nv)
    for name, val in zip(JOINTS, x):
        v[model.joints[model.getJointId(name)].idx_v] = val
    return v


def v_to_joints(model, v):
    return [float(v[model.joints[model.getJointId(n)].idx_v]) for n in JOINTS]


def matrix_to_joints(model, M):
    idx = [model.joints[model.getJointId(n)].idx_v for n in JOINTS]
    return [[float(M[i, j]) for j in idx] for i in idx]


def symmetrised(M):
    U = np.triu(M)
    return U + np.triu(M, 1).T


def object_link_of(urdf_path):
    """Child link of `contact_joint` and its inertial (mass, com, inertia about com), read
    straight from the URDF text (independent of Pinocchio's bookkeeping)."""
    root = ET.parse(urdf_path).getroot()
    for j in root.findall("joint"):
        if j.get("name") == CONTACT_FRAME:
            child = j.find("child").get("link")
            for l in root.findall("link"):
                if l.get("name") == child:
                    ine = l.find("inertial")
                    o = ine.find("origin")
                    assert o is None or [float(t) for t in o.get("rpy", "0 0 0").split()] == [0, 0, 0]
                    com = np.array([float(t) for t in o.get("xyz").split()]) if o is not None else np.zeros(3)
                    I = ine.find("inertia")
                    g = lambda k: float(I.get(k))
                    Ic = np.array([[g("ixx"), g("ixy"), g("ixz")],
                                   [g("ixy"), g("iyy"), g("iyz")],
                                   [g("ixz"), g("iyz"), g("izz")]])
                    return child, float(ine.find("mass").get("value")), com, Ic
    return None


# ------------------------------------------------------------------------------------------
# states

def make_states():
    rng = np.random.default_rng(SEED)
    lim = np.array([LIMITS.get(n, np.pi) for n in JOINTS])

    def rand_q():
        return rng.uniform(-lim, lim)

    states = [("zero", np.zeros(7), np.zeros(7), np.zeros(7))]
    for _ in range(5):
        states.append(("gravity", rand_q(), np.zeros(7), np.zeros(7)))
    # large velocities / accelerations
    states.append(("large_vel_acc", rand_q(), 3.0 * rng.choice([-1.0, 1.0], 7),
                   10.0 * rng.choice([-1.0, 1.0], 7)))                     # all at the bounds
    states.append(("large_vel_acc", rand_q(), rng.uniform(-3, 3, 7), np.zeros(7)))   # velocity only
    states.append(("large_vel_acc", rand_q(), np.zeros(7), rng.uniform(-10, 10, 7)))  # acceleration only
    for _ in range(3):
        states.append(("large_vel_acc", rand_q(), rng.uniform(-3, 3, 7), rng.uniform(-10, 10, 7)))
    # joint-limit corners of joints 2, 4, 6 (all 8 sign combinations), other joints random
    for s2 in (-1.0, 1.0):
        for s4 in (-1.0, 1.0):
            for s6 in (-1.0, 1.0):
                q = rand_q()
                q[1], q[3], q[5] = s2 * LIMITS["joint_2"], s4 * LIMITS["joint_4"], s6 * LIMITS["joint_6"]
                states.append(("limit_corner", q, rng.uniform(-1.5, 1.5, 7), rng.uniform(-5, 5, 7)))
    for _ in range(10):
        states.append(("random", rand_q(), rng.uniform(-1.5, 1.5, 7), rng.uniform(-5, 5, 7)))
    return states


# ------------------------------------------------------------------------------------------
# evaluation

def pose_of(data, fid):
    T = data.oMf[fid]
    return {"rotation": [[float(x) for x in row] for row in T.rotation],
            "translation": [float(x) for x in T.translation]}


def evaluate(model, th, thd, thdd):
    """All reference quantities of one state (dict, JSON-ready)."""
    data = model.createData()
    q, v, a = theta_to_q(model, th), theta_to_v(model, thd), theta_to_v(model, thdd)
    out = {}
    tau = pin.rnea(model, data, q, v, a).copy()
    # rnea fills data.f; forwardKinematics fills data.oMi, data.v, data.a for the frame queries
    pin.forwardKinematics(model, data, q, v, a)
    pin.updateFramePlacements(model, data)
    if model.existFrame(CONTACT_FRAME):
        fid = model.getFrameId(CONTACT_FRAME)
        w = pin.computeSupportedForceByFrame(model, data, fid)
        out["contact_force"] = [float(x) for x in w.linear]
        out["contact_moment"] = [float(x) for x in w.angular]
    poses = {}
    for name in POSE_FRAMES:
        if model.existFrame(name):
            poses[name] = pose_of(data, model.getFrameId(name))
    gravity = pin.computeGeneralizedGravity(model, model.createData(), q)
    nle = pin.nonLinearEffects(model, model.createData(), q, v)
    M = symmetrised(pin.crba(model, model.createData(), q))
    res = {"tau": v_to_joints(model, tau), "gravity": v_to_joints(model, gravity),
           "nle": v_to_joints(model, nle), "M": matrix_to_joints(model, M)}
    res.update(out)
    res["frame_poses"] = poses
    return res


def contact_checks(model, obj, states):
    """Independent checks of the contact wrench:
    static   at qd = qdd = 0 (every state's q): f = R^T (0, 0, m g), n = c x f;
    dynamic  every state: Newton-Euler of the object alone from the frame's velocity and
             acceleration (Pinocchio kinematics, object inertia read from the URDF)."""
    _, m, c, Ic = obj
    I6 = pin.Inertia(m, c, Ic)
    g = np.array(GRAVITY)
    fid = model.getFrameId(CONTACT_FRAME)
    static_res, dyn_res = 0.0, 0.0
    for _, th, thd, thdd in states:
        data = model.createData()
        q = theta_to_q(model, th)
        z = np.zeros(model.nv)
        pin.rnea(model, data, q, z, z)
        pin.forwardKinematics(model, data, q, z, z)
        pin.updateFramePlacements(model, data)
        w = pin.computeSupportedForceByFrame(model, data, fid)
        R = data.oMf[fid].rotation
        f_exp = R.T @ (-m * g)
        static_res = max(static_res, np.abs(w.linear - f_exp).max(),
                         np.abs(w.angular - np.cross(c, f_exp)).max())
        # dynamic
        data = model.createData()
        v, a = theta_to_v(model, thd), theta_to_v(model, thdd)
        pin.rnea(model, data, q, v, a)
        pin.forwardKinematics(model, data, q, v, a)
        pin.updateFramePlacements(model, data)
        w = pin.computeSupportedForceByFrame(model, data, fid)
        vf = pin.getFrameVelocity(model, data, fid, pin.LOCAL)
        af = pin.getFrameAcceleration(model, data, fid, pin.LOCAL)
        R = data.oMf[fid].rotation
        a_gf = pin.Motion(af.linear - R.T @ g, af.angular)     # gravity as an upward base acceleration
        w_ne = I6 * a_gf + vf.cross(I6 * vf)
        dyn_res = max(dyn_res, np.abs(w.vector - w_ne.vector).max())
    return static_res, dyn_res


def consistency_checks(model, states):
    """gravity == rnea(q,0,0) and nle == rnea(q,qd,0) - (sanity of the recorded quantities)."""
    r = 0.0
    for _, th, thd, thdd in states:
        d = model.createData()
        q, v = theta_to_q(model, th), theta_to_v(model, thd)
        z = np.zeros(model.nv)
        r = max(r, np.abs(pin.rnea(model, d, q, z, z) - pin.computeGeneralizedGravity(model, d, q)).max(),
                np.abs(pin.rnea(model, d, q, v, z) - pin.nonLinearEffects(model, d, q, v)).max())
    return r


def build_cases(models=MODELS, states=None, verbose=True):
    states = make_states() if states is None else states
    cases = []
    for name, src, model_file in models:
        obj = object_link_of(src)
        for arm in (None, ARMATURE):
            model = load_model(src, arm)
            case = {"id": "%s/%s" % (name, "armature" if arm else "no_armature"),
                    "name": name, "model_file": model_file,
                    "reference_source": os.path.relpath(src, REPO),
                    "armature": None if arm is None else list(arm),
                    "object_link": obj[0] if obj else None,
                    "contact_frame": CONTACT_FRAME if obj else None,
                    "object_mass": obj[1] if obj else None,
                    "states": []}
            for kind, th, thd, thdd in states:
                st = {"kind": kind, "q": [float(x) for x in th], "qd": [float(x) for x in thd],
                      "qdd": [float(x) for x in thdd]}
                st.update(evaluate(model, th, thd, thdd))
                case["states"].append(st)
            checks = {"max_abs_rnea_vs_gravity_nle": consistency_checks(model, states)}
            if obj:
                s, dres = contact_checks(model, obj, states)
                checks["contact_static_residual"] = s
                checks["contact_newton_euler_residual"] = dres
            case["checks"] = checks
            cases.append(case)
            if verbose:
                print("%-28s %2d states  checks %s" % (case["id"], len(case["states"]),
                      ", ".join("%s=%.2e" % kv for kv in checks.items())))
    return cases


def write_json(out, path):
    """Plain JSON (floats in repr, i.e. shortest round-trip, precision), one state per line."""
    head = {k: v for k, v in out.items() if k != "cases"}
    lines = ["{"]
    for k, v in head.items():
        lines.append(" %s: %s," % (json.dumps(k), json.dumps(v)))
    lines.append(' "cases": [')
    for ci, case in enumerate(out["cases"]):
        lines.append("  {")
        for k, v in case.items():
            if k != "states":
                lines.append("   %s: %s," % (json.dumps(k), json.dumps(v)))
        lines.append('   "states": [')
        n = len(case["states"])
        for si, st in enumerate(case["states"]):
            lines.append("    " + json.dumps(st) + ("," if si + 1 < n else ""))
        lines.append("   ]")
        lines.append("  }" + ("," if ci + 1 < len(out["cases"]) else ""))
    lines.append(" ]")
    lines.append("}")
    text = "\n".join(lines) + "\n"
    assert json.loads(text) == out
    with open(path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(REPO, "tests", "data", "pinocchio_reference.json"))
    args = ap.parse_args()
    for _, src, _ in MODELS:
        if not os.path.exists(src):
            sys.exit("missing %s (set WAITR_REFERENCE_DIR to the shared reference folder)" % src)
    out = {"generator": "pinocchio %s (PyPI pin), tests/reference/make_pinocchio_vectors.py" % pin.__version__,
           "gravity": GRAVITY,
           "seed": SEED,
           "joint_order": JOINTS,
           "units": "rad, rad/s, rad/s^2, N m, N, kg m^2, m",
           "contact_wrench": "force/moment the tray exerts on the object, in the contact_joint "
                             "frame, moment about its origin (Pinocchio computeSupportedForceByFrame)",
           "cases": build_cases()}
    write_json(out, args.out)
    print("wrote", os.path.relpath(args.out, REPO))


if __name__ == "__main__":
    main()
