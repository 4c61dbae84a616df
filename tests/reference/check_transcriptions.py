"""Check that waitr's transcribed URDFs reproduce the originals they were written from.

usage (from the repository root, after make_pinocchio_vectors.py; shared folder as there):

    python3 tests/reference/check_transcriptions.py

Two checks for each transcription (tests/data/models/kinova_gen3_arm.urdf against Kinova's
ros_kortex V12 URDF, tests/data/models/waitr_sim.urdf against the WAITR reference simulation
model):
  1. the URDF trees: every joint (type, parent, child, origin, axis, limits) and every link
     inertial (mass, COM, inertia) parsed as doubles and compared exactly;
  2. the dynamics: the transcription is loaded in Pinocchio and every quantity stored in
     tests/data/pinocchio_reference.json (computed from the original) is recomputed at every
     state; the largest absolute and normwise-relative differences are printed.
Exit status 1 if a difference exceeds 1e-12 (relative) or a tree differs.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_pinocchio_vectors as mpv  # noqa: E402

TRANSCRIBED = ("kinova_gen3_arm", "waitr_sim")
TOL = 1e-12


def floats(s):
    return tuple(float(t) for t in s.split()) if s is not None else None


def tree(path):
    root = ET.parse(path).getroot()
    joints, links = {}, {}
    for j in root.findall("joint"):
        o, ax, lim = j.find("origin"), j.find("axis"), j.find("limit")
        joints[j.get("name")] = {
            "type": j.get("type"),
            "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
            "xyz": floats(o.get("xyz", "0 0 0")) if o is not None else (0.0,) * 3,
            "rpy": floats(o.get("rpy", "0 0 0")) if o is not None else (0.0,) * 3,
            "axis": floats(ax.get("xyz")) if ax is not None else None,
            "limit": {k: float(v) for k, v in lim.attrib.items()} if lim is not None else None}
    for l in root.findall("link"):
        ine = l.find("inertial")
        if ine is None:
            links[l.get("name")] = None
            continue
        o = ine.find("origin")
        links[l.get("name")] = {
            "mass": float(ine.find("mass").get("value")),
            "xyz": floats(o.get("xyz", "0 0 0")) if o is not None else (0.0,) * 3,
            "rpy": floats(o.get("rpy", "0 0 0")) if o is not None else (0.0,) * 3,
            "inertia": {k: float(v) for k, v in ine.find("inertia").attrib.items()}}
    return joints, links


def compare_trees(orig, mine):
    (jo, lo), (jm, lm) = tree(orig), tree(mine)
    problems = []
    for name in sorted(set(jo) | set(jm)):
        if jo.get(name) != jm.get(name):
            problems.append("joint %s: %s vs %s" % (name, jo.get(name), jm.get(name)))
    for name in sorted(set(lo) | set(lm)):
        if lo.get(name) != lm.get(name):
            problems.append("link %s: %s vs %s" % (name, lo.get(name), lm.get(name)))
    return problems, len(jo), len(lo)


def flatten(x):
    if isinstance(x, dict):
        return {k: flatten(v) for k, v in x.items()}
    return np.asarray(x, dtype=float)


def diff(ref, new, prefix=""):
    """{quantity: (max abs diff, normwise relative diff)} over nested dicts of arrays."""
    out = {}
    for k, r in ref.items():
        n = new[k]
        if isinstance(r, dict):
            out.update(diff(r, n, prefix + k + "."))
        else:
            r, n = np.asarray(r, float), np.asarray(n, float)
            a = float(np.abs(r - n).max())
            scale = float(np.abs(r).max())
            out[prefix + k] = (a, a / scale if scale > 0 else a)
    return out


def main():
    ref_path = os.path.join(mpv.REPO, "tests", "data", "pinocchio_reference.json")
    ref = json.load(open(ref_path))
    srcs = {name: src for name, src, _ in mpv.MODELS}
    ok = True
    for name in TRANSCRIBED:
        case0 = next(c for c in ref["cases"] if c["name"] == name)
        mine = os.path.join(mpv.REPO, case0["model_file"])
        problems, nj, nl = compare_trees(srcs[name], mine)
        print("%s: URDF tree (%d joints, %d links) %s" % (
            case0["model_file"], nj, nl, "identical" if not problems else "DIFFERS"))
        for p in problems:
            print("   ", p)
        ok &= not problems
    for case in ref["cases"]:
        if case["name"] not in TRANSCRIBED:
            continue
        model = mpv.load_model(os.path.join(mpv.REPO, case["model_file"]), case["armature"])
        worst = {}
        for st in case["states"]:
            new = mpv.evaluate(model, np.array(st["q"]), np.array(st["qd"]), np.array(st["qdd"]))
            keys = [k for k in st if k not in ("kind", "q", "qd", "qdd")]
            assert sorted(keys) == sorted(new), (keys, list(new))
            for q, (a, r) in diff({k: st[k] for k in keys}, new).items():
                wa, wr = worst.get(q, (0.0, 0.0))
                worst[q] = (max(wa, a), max(wr, r))
        max_rel = max(r for _, r in worst.values())
        max_abs = max(a for a, _ in worst.values())
        print("%-28s %d states: max abs diff %.3e, max normwise rel diff %.3e" % (
            case["id"], len(case["states"]), max_abs, max_rel))
        for q, (a, r) in sorted(worst.items()):
            print("    %-42s abs %.3e  rel %.3e" % (q, a, r))
        ok &= max_rel <= TOL
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
