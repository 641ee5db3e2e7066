#!/usr/bin/env python3
"""Peer benchmark: MuJoCo's mj_step on the testbed's cell, beside our two plants.

For each case of `run-scenario bench` (planar/spatial, rigid/compliant object) this builds one
MuJoCo model of the whole cell from the two URDFs and the case's set-up (as `run-scenario bench
--json` prints it), checks that it is the same cell (end-effector poses and joint-space mass
matrices at q0; Pinocchio as a third opinion), then times interleaved rounds: ours
(`run-scenario bench --json --rounds 1 --case C`, reference and Rapier) and MuJoCo, each round
from rest at q0 under the held torques. See bench/peers/README.md.

Run through bench/peers/run.sh (it makes the venv and builds the spring plugin).
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import mujoco

ROOT = Path(__file__).resolve().parents[2]
CASES = ["planar-rigid", "planar-compliant", "spatial-rigid", "spatial-compliant"]
FUSE = '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>'
PLUGIN = "testbed.spring"

# The two weld settings of the rigid object: (solref, solimp).
WELD_STIFF = ([0.002, 1.0], [0.9999, 0.9999, 0.001, 0.5, 2.0])
WELD_DEFAULT = ([0.02, 1.0], [0.9, 0.95, 0.001, 0.5, 2.0])
# Impedance of the soft-weld stand-in for the compliant object (constant: dmin = dmax).
SOFT_WELD_D = 0.01

FK_TOL_M = 1e-9
FK_TOL_RAD = 1e-9
M_TOL_REL = 1e-9


class CheckFailed(RuntimeError):
    pass


# ------------------------------------------------------------------------------------------------
# small rotation helpers (quaternions w, x, y, z)


def qmul(a, b):
    out = np.empty(4)
    mujoco.mju_mulQuat(out, np.asarray(a, float), np.asarray(b, float))
    return out


def qconj(a):
    a = np.asarray(a, float)
    return np.array([a[0], -a[1], -a[2], -a[3]])


def qmat(q):
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(q, float))
    return out.reshape(3, 3)


def qangle(q):
    """Rotation angle of a unit quaternion, in [0, π], accurate near 0."""
    q = np.asarray(q, float)
    return 2.0 * math.atan2(np.linalg.norm(q[1:]), abs(q[0]))


def qaxis(axis, angle):
    out = np.empty(4)
    mujoco.mju_axisAngle2Quat(out, np.asarray(axis, float), float(angle))
    return out


def relpose(p1, q1, p2, q2):
    """X1⁻¹ X2 as (position, quaternion)."""
    return qmat(q1).T @ (np.asarray(p2) - np.asarray(p1)), qmul(qconj(q1), q2)


# ------------------------------------------------------------------------------------------------
# our plants


def snapshot_binary(src: Path, out_dir: Path) -> tuple[Path, str]:
    """A copy of run-scenario for the whole run (the work tree's may be rebuilt meanwhile)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    dst = out_dir / "run-scenario.snapshot"
    shutil.copy2(src, dst)
    sha = hashlib.sha256(dst.read_bytes()).hexdigest()[:12]
    mtime = datetime.datetime.fromtimestamp(src.stat().st_mtime).isoformat(timespec="seconds")
    return dst, f"sha256 {sha}, built {mtime}"


# Steps per episode of our plants, as MuJoCo's (`--episode`; 0, one run, is `steps` for ours).
OURS_EPISODE = 1000
# The cell and squeeze of every `run-scenario bench` call (`--cell`, `--squeeze`).
CELL_ARGS: list = []


def run_ours(binary: Path, steps: int, cases: list[str], extra: list[str] = ()) -> dict:
    episode = OURS_EPISODE if OURS_EPISODE > 0 else steps
    cmd = [str(binary), "bench", "--json", "--rounds", "1", "--steps", str(steps),
           "--episode", str(episode), *CELL_ARGS, *extra]
    for c in cases:
        cmd += ["--case", c]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        err = out.stderr.strip()
        raise OursFailed(err.splitlines()[-1] if err else f"exit {out.returncode}")
    return json.loads(out.stdout)


class OursFailed(RuntimeError):
    pass


OUR_PLANTS = [
    ("ours: reference", ["--plant", "reference"]),
    ("ours: Rapier, 1 substep", ["--plant", "rapier", "--substeps", "1"]),
    ("ours: Rapier, 4 substeps", ["--plant", "rapier", "--substeps", "4"]),
]


def our_key(r: dict) -> str:
    if r["plant"] == "reference":
        return "ours: reference"
    return f"ours: Rapier, {r['substeps']} substep" + ("s" if r["substeps"] > 1 else "")


FALLBACK: dict = {}  # (case, key) -> (steps that worked, why fewer), kept across rounds


def run_ours_case(binary: Path, steps: int, case: str) -> tuple[list, dict]:
    """One round of our plants on `case`: their rows, and {key: error} of any that failed. A
    failing plant is rerun alone, at `steps`, then at half as many steps and so on down to
    1000 (the row says so), so that the others still count and it still gets a time; later
    rounds start at the step count that worked."""
    if not any(k[0] == case for k in FALLBACK):
        try:
            return run_ours(binary, steps, [case])["rounds"], {}
        except OursFailed:
            pass
    rows, errors = [], {}
    for key, extra in OUR_PLANTS:
        n, first = FALLBACK.get((case, key), (steps, None))
        while True:
            try:
                got = run_ours(binary, n, [case], extra)["rounds"]
            except OursFailed as e:
                err = str(e).removeprefix("error: ")
                first = first or f"at {n} steps: {err}"
                if n // 2 < min(1000, steps):
                    errors[key] = first + (f"; at {n} steps: {err}" if n != steps else "")
                    break
                n //= 2
                continue
            if n != steps:
                FALLBACK[(case, key)] = (n, first)
                for r in got:
                    r["fallback"] = f"{n} steps; {first}"
            rows += got
            break
    return rows, errors


# ------------------------------------------------------------------------------------------------
# the MuJoCo cell


def held_joints(arm: dict) -> list:
    """The URDF's moving joints that are neither free nor braked (a gripper's fingers), at the
    positions the testbed holds them (`robot::urdf_load`: the arm file's `held`, a mimic joint at
    `multiplier × master + offset`, else 0 or the nearest limit). Re-stated here for the peer
    model; the FK and M(q0) checks against the set-up catch any disagreement."""
    import tomllib
    import xml.etree.ElementTree as ET

    urdf = ROOT / arm["urdf"]
    held: dict = {}
    arm_file = urdf.parent / "arm.toml"
    if arm_file.is_file():
        spec = tomllib.loads(arm_file.read_text())
        if spec.get("urdf") == urdf.name:
            held = dict(spec.get("held", {}))
    taken = set(arm["free_joints"]) | {n for n, _ in arm["braked"]}
    out, mimics = {}, []
    for j in ET.parse(urdf).getroot().iter("joint"):
        name = j.get("name")
        if j.get("type") == "fixed" or name in taken:
            continue
        m = j.find("mimic")
        if m is not None:
            mimics.append((name, m.get("joint"), float(m.get("multiplier", 1.0)),
                           float(m.get("offset", 0.0))))
            continue
        lim = j.find("limit")
        lo, hi = (float(lim.get("lower", 0.0)), float(lim.get("upper", 0.0))) if lim is not None \
            else (0.0, 0.0)
        out[name] = held.get(name, min(max(0.0, lo), hi) if lo <= hi else 0.0)
    for name, master, k, off in mimics:
        out[name] = k * out[master] + off
    return sorted(out.items())


def arm_spec(arm: dict) -> mujoco.MjSpec:
    """One arm from its URDF: no fused links, braked and held joints folded into the bodies'
    poses, armature from the set-up, no damping, no friction, no limits, no geoms, no meshes."""
    text = (ROOT / arm["urdf"]).read_text()
    i = text.index(">", text.index("<robot")) + 1
    spec = mujoco.MjSpec.from_string(text[:i] + FUSE + text[i:])
    for g in list(spec.geoms):
        spec.delete(g)
    for mesh in list(spec.meshes):
        spec.delete(mesh)
    # the mimic joints' couplings go with the held joints
    for e in list(spec.equalities):
        spec.delete(e)
    # the end-effector frame as a site too: it survives the fusion of static bodies
    spec.body(arm["ee_frame"]).add_site(name="ee_site")
    joints = {j.name: j for j in spec.joints}
    for name, pos in list(arm["braked"]) + held_joints(arm):
        j = joints.pop(name)
        b = j.parent
        rb = qmat(b.quat)
        axis = np.asarray(j.axis, float) / np.linalg.norm(j.axis)
        jp = np.asarray(j.pos, float)
        if j.type == mujoco.mjtJoint.mjJNT_HINGE:
            qj = qaxis(axis, pos)
            # B' = B · T(p) R(a, θ) T(−p)
            b.pos = np.asarray(b.pos) + rb @ (jp - qmat(qj) @ jp)
            b.quat = qmul(b.quat, qj)
        elif j.type == mujoco.mjtJoint.mjJNT_SLIDE:
            b.pos = np.asarray(b.pos) + rb @ (axis * pos)
        else:
            raise CheckFailed(f"{arm['name']}: braked joint {name} is neither hinge nor slide")
        spec.delete(j)
    if set(joints) != set(arm["free_joints"]):
        raise CheckFailed(
            f"{arm['name']}: URDF joints {sorted(joints)} left free, set-up says "
            f"{sorted(arm['free_joints'])}"
        )
    for name, armature in zip(arm["free_joints"], arm["armature"]):
        j = joints[name]
        j.armature = armature
        j.damping = np.zeros_like(np.asarray(j.damping, float))
        j.frictionloss = 0.0
        j.stiffness = np.zeros_like(np.asarray(j.stiffness, float))
        j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        j.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
    return spec


def cell_spec(setup: dict) -> mujoco.MjSpec:
    """Both arms in one world, each URDF root at its base pose; nothing between them yet."""
    top = mujoco.MjSpec()
    top.modelname = f"cell-{setup['case']}"
    top.compiler.degree = False
    top.compiler.fusestatic = False
    top.compiler.discardvisual = True
    top.compiler.autolimits = True
    top.option.timestep = setup["dt"]
    top.option.gravity = setup["gravity"]
    top.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    for arm in setup["arms"]:
        frame = top.worldbody.add_frame(pos=arm["base_xyz"], quat=arm["base_quat_wxyz"])
        top.attach(arm_spec(arm), prefix=f"{arm['name']}/", frame=frame)
    return top


class Cell:
    """A compiled model of one case with the lookup tables the runs need."""

    def __init__(self, model: mujoco.MjModel, setup: dict, label: str):
        self.m = model
        self.setup = setup
        self.label = label
        m = model
        self.ee = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{a['name']}/ee_site")
            for a in setup["arms"]
        ]
        if min(self.ee) < 0:
            raise CheckFailed(f"{label}: no 'ee_site' after compiling")
        self.ee_body = [int(m.site_bodyid[i]) for i in self.ee]
        self.qadr, self.vadr = [], []
        for a in setup["arms"]:
            ids = [
                mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{a['name']}/{j}")
                for j in a["free_joints"]
            ]
            if min(ids) < 0:
                raise CheckFailed(f"{label}: joint of {a['name']} missing")
            self.qadr.append(np.array([m.jnt_qposadr[i] for i in ids]))
            self.vadr.append(np.array([m.jnt_dofadr[i] for i in ids]))
        n = sum(len(a["free_joints"]) for a in setup["arms"])
        if m.nq != n or m.nv != n:
            raise CheckFailed(f"{label}: nq={m.nq}, nv={m.nv}, the set-up has {n} free joints")

    def data(self) -> mujoco.MjData:
        """Fresh data at rest at q0 with the held torques applied."""
        d = mujoco.MjData(self.m)
        self.reset(d)
        return d

    def reset(self, d) -> None:
        """Back to rest at q0 (zero velocity, no warm start), the held torques applied."""
        mujoco.mj_resetData(self.m, d)
        for k, a in enumerate(self.setup["arms"]):
            d.qpos[self.qadr[k]] = a["q0"]
            d.qfrc_applied[self.vadr[k]] = a["tau"]
        mujoco.mj_forward(self.m, d)

    def q0(self) -> np.ndarray:
        q = np.zeros(self.m.nq)
        for k, a in enumerate(self.setup["arms"]):
            q[self.qadr[k]] = a["q0"]
        return q

    def ee_pose(self, d, k):
        i = self.ee[k]
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, d.site_xmat[i])
        return d.site_xpos[i].copy(), q

    def rel(self, d):
        (p1, q1), (p2, q2) = self.ee_pose(d, 0), self.ee_pose(d, 1)
        return relpose(p1, q1, p2, q2)

    def full_m(self, d):
        M = np.zeros((self.m.nv, self.m.nv))
        mujoco.mj_fullM(self.m, d, M)
        return M


# ------------------------------------------------------------------------------------------------
# checks: is this the same cell?


def check_fk(cell: Cell, d) -> dict:
    out = {}
    for k, a in enumerate(cell.setup["arms"]):
        p, q = cell.ee_pose(d, k)
        dp = float(np.linalg.norm(p - np.asarray(a["ee_xyz"])))
        dr = qangle(qmul(qconj(a["ee_quat_wxyz"]), q))
        out[a["name"]] = (dp, dr)
        if dp > FK_TOL_M or dr > FK_TOL_RAD:
            raise CheckFailed(
                f"{cell.label}: {a['name']} ee at q0 is {dp:.3e} m / {dr:.3e} rad from the set-up's"
            )
    return out


def check_mass_matrix(cell: Cell, d, extra=None) -> dict:
    """Each arm's block of mj_fullM against the set-up's M(q0) (armature included); the blocks
    between the arms must be zero. `extra[k]`, if given, is subtracted from arm k's block first
    (the object's contribution)."""
    M = cell.full_m(d)
    out = {}
    for k, a in enumerate(cell.setup["arms"]):
        blk = M[np.ix_(cell.vadr[k], cell.vadr[k])]
        if extra is not None:
            blk = blk - extra[k]
        ref = np.asarray(a["mass_matrix"])
        rel = float(np.max(np.abs(blk - ref)) / np.max(np.abs(ref)))
        out[a["name"]] = rel
        if rel > M_TOL_REL:
            raise CheckFailed(
                f"{cell.label}: {a['name']} M(q0) differs from the set-up's by {rel:.3e} "
                f"(relative)\nMuJoCo:\n{blk}\nset-up:\n{ref}"
            )
    cross = float(np.max(np.abs(M[np.ix_(cell.vadr[0], cell.vadr[1])])))
    if cross != 0.0:
        raise CheckFailed(f"{cell.label}: the arms are coupled in M ({cross:.3e})")
    return out


def object_contribution(cell: Cell, d) -> list:
    """The set-up's object on arm 1's ee, per arm block: m J_cᵀ J_c + J_rᵀ I_W J_r at its centre
    (whether MuJoCo keeps it as a body of its own or fused it into its parent)."""
    m, setup = cell.m, cell.setup
    jp = np.zeros((3, m.nv))
    jr = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jp, jr, np.asarray(setup["object_centre"], float), cell.ee_body[0])
    full = setup["object_mass"] * jp.T @ jp + jr.T @ np.diag(setup["object_inertia"]) @ jr
    return [full[np.ix_(v, v)] for v in cell.vadr]


def check_pinocchio(setup: dict) -> dict:
    """FK of `ee` and M(q0) from the URDF by Pinocchio, braked joints locked."""
    try:
        import pinocchio as pin
    except ImportError:
        return {"skipped": "pinocchio not installed"}
    out = {}
    for a in setup["arms"]:
        model = pin.buildModelFromUrdf(str(ROOT / a["urdf"]))
        qref = pin.neutral(model)
        lock = []
        for name, pos in list(a["braked"]) + held_joints(a):
            jid = model.getJointId(name)
            qref[model.joints[jid].idx_q] = pos
            lock.append(jid)
        red = pin.buildReducedModel(model, lock, qref) if lock else model
        q = pin.neutral(red)
        for name, val, arm in zip(a["free_joints"], a["q0"], a["armature"]):
            jid = red.getJointId(name)
            q[red.joints[jid].idx_q] = val
            red.armature[red.joints[jid].idx_v] = arm
        order = [red.joints[red.getJointId(n)].idx_v for n in a["free_joints"]]
        data = red.createData()
        M = pin.crba(red, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        M = M[np.ix_(order, order)]
        ref = np.asarray(a["mass_matrix"])
        rel = float(np.max(np.abs(M - ref)) / np.max(np.abs(ref)))
        pin.framesForwardKinematics(red, data, q)
        x = data.oMf[red.getFrameId(a["ee_frame"])]
        w, xx, y, z = a["base_quat_wxyz"]
        base = pin.SE3(pin.Quaternion(w, xx, y, z).matrix(), np.asarray(a["base_xyz"]))
        x = base * x
        dp = float(np.linalg.norm(x.translation - np.asarray(a["ee_xyz"])))
        qe = pin.Quaternion(x.rotation)
        dr = qangle(qmul(qconj(a["ee_quat_wxyz"]), [qe.w, qe.x, qe.y, qe.z]))
        out[a["name"]] = {"fk_m": dp, "fk_rad": dr, "M_rel": rel}
        if dp > FK_TOL_M or dr > FK_TOL_RAD or rel > M_TOL_REL:
            raise CheckFailed(f"{setup['case']}: Pinocchio disagrees with the set-up: {out}")
    return out


# ------------------------------------------------------------------------------------------------
# building the cases


EULER = mujoco.mjtIntegrator.mjINT_EULER
IMPLICITFAST = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
FUSED = " (fused)"
# The key's tail of the row that steps the primary model one mj_step call at a time from Python.
FROM_PYTHON = ", one mj_step call per step from Python"


def add_weld(spec: mujoco.MjSpec, setup: dict, p_rel, q_rel, solref, solimp):
    """A weld between the two ee bodies at their relative pose at q0 (anchor: ee2's origin)."""
    weld = spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name="closure",
        name1=f"{setup['arms'][0]['name']}/{setup['arms'][0]['ee_frame']}",
        name2=f"{setup['arms'][1]['name']}/{setup['arms'][1]['ee_frame']}",
    )
    data = np.array(weld.data, float)
    data[0:3] = 0.0
    data[3:6] = p_rel
    data[6:10] = q_rel
    weld.data = data
    weld.solref = solref
    weld.solimp = solimp
    return weld


def compile_both(spec: mujoco.MjSpec, setup: dict, label: str) -> tuple[Cell, Cell]:
    """The model as asked (fusestatic off) and with static bodies fused (MuJoCo's default for
    URDF; the ee bodies a weld names stay, the ee sites always do)."""
    spec.compiler.fusestatic = False
    plain = Cell(spec.compile(), setup, label)
    spec.compiler.fusestatic = True
    fused = Cell(spec.compile(), setup, label + FUSED)
    spec.compiler.fusestatic = False
    return plain, fused


def build_case(setup: dict, plugin_ok: bool) -> tuple[dict, dict]:
    """The timed models of one case and the check report. Settings are tuples
    (name, model key, (solref, solimp) or None, integrator, primary)."""
    case = setup["case"]
    report: dict = {}
    # 1. the bare cell: FK and M against the set-up
    top = cell_spec(setup)
    bare = Cell(top.compile(), setup, f"{case} (bare)")
    d = bare.data()
    report["fk_bare"] = check_fk(bare, d)
    report["M_rel_bare"] = check_mass_matrix(bare, d)
    report["pinocchio"] = check_pinocchio(setup)
    p_rel, q_rel = bare.rel(d)
    (p1, q1) = bare.ee_pose(d, 0)
    report["bodies"] = {"unfused": int(bare.m.nbody)}

    models: dict = {}
    if setup["object"] == "rigid":
        # the object: a body fixed under arm 1's ee at the centre C, axes = W at q0
        ee1 = top.body(f"{setup['arms'][0]['name']}/{setup['arms'][0]['ee_frame']}")
        c = np.asarray(setup["object_centre"])
        obj = ee1.add_body(name="object", pos=qmat(q1).T @ (c - p1), quat=qconj(q1))
        obj.explicitinertial = True
        obj.mass = setup["object_mass"]
        obj.inertia = setup["object_inertia"]
        obj.ipos = [0, 0, 0]
        obj.iquat = [1, 0, 0, 0]
        add_weld(top, setup, p_rel, q_rel, *WELD_STIFF)
        plain, fused = compile_both(top, setup, f"{case} weld")
        d = plain.data()
        oid = mujoco.mj_name2id(plain.m, mujoco.mjtObj.mjOBJ_BODY, "object")
        dc = float(np.linalg.norm(d.xipos[oid] - c))
        dr = float(np.max(np.abs(d.ximat[oid].reshape(3, 3) - np.eye(3))))
        if dc > FK_TOL_M or dr > FK_TOL_RAD:
            raise CheckFailed(f"{case}: object centre off by {dc:.3e} m, axes by {dr:.3e}")
        report["object_centre_m"] = dc
        mi = np.asarray(plain.m.body_inertia[oid])
        if abs(plain.m.body_mass[oid] - setup["object_mass"]) > 1e-12 or np.max(
            np.abs(mi - np.asarray(setup["object_inertia"]))
        ) > 1e-15:
            raise CheckFailed(f"{case}: object mass/inertia {plain.m.body_mass[oid]}, {mi}")
        for key, cell in (("weld", plain), ("weld_fused", fused)):
            d = cell.data()
            report[f"fk {key}"] = check_fk(cell, d)
            report[f"M_rel_object {key}"] = check_mass_matrix(cell, d, object_contribution(cell, d))
            report[f"weld_residual_q0 {key}"] = weld_residual_at_q0(cell, d)
            models[key] = cell
        report["bodies"]["fused"] = int(fused.m.nbody)
        settings = [
            ("weld stiff", "weld", WELD_STIFF, EULER, True),
            ("weld stiff", "weld", WELD_STIFF, IMPLICITFAST, False),
            ("weld default", "weld", WELD_DEFAULT, EULER, False),
            ("weld default", "weld", WELD_DEFAULT, IMPLICITFAST, False),
            ("weld stiff" + FUSED, "weld_fused", WELD_STIFF, EULER, False),
        ]
    else:
        k = np.asarray(setup["spring_stiffness"], float)
        c = np.asarray(setup["spring_damping"], float)
        settings = []
        if plugin_ok:
            # exact: the testbed's spring law as a passive-force engine plugin
            sp = cell_spec(setup)
            if PLUGIN not in [p.plugin_name for p in sp.plugins]:
                sp.activate_plugin(PLUGIN)
            plug = sp.add_plugin(name="spring", plugin_name=PLUGIN, active=True)
            plug.config = {
                "site1": f"{setup['arms'][0]['name']}/ee_site",
                "site2": f"{setup['arms'][1]['name']}/ee_site",
                "stiffness": " ".join(repr(float(x)) for x in k),
                "damping": " ".join(repr(float(x)) for x in c),
                "rest_pos": " ".join(repr(float(x)) for x in p_rel),
                "rest_quat": " ".join(repr(float(x)) for x in q_rel),
                "abs_quat": " ".join(repr(float(x)) for x in half_rotation(q_rel)),
            }
            plain, fused = compile_both(sp, setup, f"{case} spring plugin")
            for key, cell in (("plugin", plain), ("plugin_fused", fused)):
                d = cell.data()
                report[f"fk {key}"] = check_fk(cell, d)
                report[f"M_rel {key}"] = check_mass_matrix(cell, d)
                f = spring_state(cell, d)
                if np.max(np.abs(f)) > 1e-6:
                    raise CheckFailed(f"{cell.label}: the spring is not at rest at q0: {f}")
                report[f"spring_wrench_q0 {key}"] = float(np.max(np.abs(f)))
                report[f"spring_law {key}"] = check_spring_law(cell)
                models[key] = cell
            report["bodies"]["fused"] = int(fused.m.nbody)
            settings += [
                ("spring plugin", "plugin", None, EULER, True),
                ("spring plugin", "plugin", None, IMPLICITFAST, False),
                ("spring plugin" + FUSED, "plugin_fused", None, EULER, False),
            ]
        # the native stand-in: a soft weld with solref = (−k, −b), calibrated at q0
        sw = cell_spec(setup)
        solimp = [SOFT_WELD_D, SOFT_WELD_D, 0.001, 0.5, 2.0]
        add_weld(sw, setup, p_rel, q_rel, [-1.0, -1.0], solimp)
        cell = Cell(sw.compile(), setup, f"{case} soft weld")
        d = cell.data()
        report["fk softweld"] = check_fk(cell, d)
        report["weld_residual_q0 softweld"] = weld_residual_at_q0(cell, d)
        kk, bb, cal = calibrate_soft_weld(cell, k[:3], c[:3])
        report["soft_weld"] = cal
        models["softweld"] = cell
        soft = ([-kk, -bb], solimp)
        settings.append(("soft weld (-k,-b)", "softweld", soft, EULER, not plugin_ok))
    return {"models": models, "settings": settings}, report


def dense_efc_j(m, d) -> np.ndarray:
    if not mujoco.mj_isSparse(m):
        return d.efc_J[: d.nefc * m.nv].reshape(d.nefc, m.nv).copy()
    J = np.zeros((d.nefc, m.nv))
    for i in range(d.nefc):
        a, n = d.efc_J_rowadr[i], d.efc_J_rownnz[i]
        J[i, d.efc_J_colind[a : a + n]] = d.efc_J[a : a + n]
    return J


def soft_weld_stiffness(cell: Cell, d) -> tuple[np.ndarray, np.ndarray]:
    """The soft weld's stiffness and damping at the state in d, in its constraint rows:
    with aref = −b v − k·imp·r (efc_KBIP) and f = (A + R)⁻¹ (aref − a0), A = J M⁻¹ Jᵀ exact,
    the force answers r and v with −(A + R)⁻¹ diag(k·imp) and −(A + R)⁻¹ diag(b)."""
    m = cell.m
    rows = weld_rows(cell, d)
    J = dense_efc_j(m, d)[rows]
    X = np.zeros_like(J)
    mujoco.mj_solveM(m, d, X, J)
    A = J @ X.T
    G = np.linalg.inv(A + np.diag(d.efc_R[rows]))
    kbip = d.efc_KBIP[: 4 * d.nefc].reshape(d.nefc, 4)[rows]
    return G @ np.diag(kbip[:, 0] * kbip[:, 2]), G @ np.diag(kbip[:, 1])


def calibrate_soft_weld(cell: Cell, k_t: np.ndarray, c_t: np.ndarray):
    """solref = (−k, −b) such that the weld's translational rows have the spring's K and D at
    q0 (both are linear in k, b); the rotational rows share k, b and get what follows."""
    m = cell.m
    m.eq_solref[0] = [-1.0, -1.0]
    d = cell.data()
    K1, D1 = soft_weld_stiffness(cell, d)
    kk = float(np.mean(k_t) / np.mean(np.diag(K1)[:3]))
    bb = float(np.mean(c_t) / np.mean(np.diag(D1)[:3]))
    m.eq_solref[0] = [-kk, -bb]
    d = cell.data()
    K, D = soft_weld_stiffness(cell, d)
    rows = weld_rows(cell, d)
    off = K - np.diag(np.diag(K))
    return (
        kk,
        bb,
        {
            "solref": [-kk, -bb],
            "solimp_d": SOFT_WELD_D,
            "K_diag_rows": np.diag(K).tolist(),
            "D_diag_rows": np.diag(D).tolist(),
            "K_offdiag_max": float(np.max(np.abs(off))),
            "R_over_diagA": (d.efc_R[rows] / d.efc_diagA[rows]).tolist(),
        },
    )


def half_rotation(q):
    """The rotation halfway from identity to q (the rest absolute frame in frame 1)."""
    q = np.asarray(q, float)
    if q[0] < 0:
        q = -q
    h = np.array([1.0 + q[0], q[1], q[2], q[3]])
    return h / np.linalg.norm(h)


def weld_rows(cell: Cell, d) -> np.ndarray:
    return np.where(
        (d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (d.efc_id[: d.nefc] == 0)
    )[0]


def weld_residual_at_q0(cell: Cell, d) -> float:
    """The weld's constraint violation at q0: ~0 if relpose has MuJoCo's convention."""
    rows = weld_rows(cell, d)
    if len(rows) != 6:
        raise CheckFailed(f"{cell.label}: the weld has {len(rows)} rows, not 6")
    r = float(np.max(np.abs(d.efc_pos[rows])))
    if r > 1e-9:
        raise CheckFailed(f"{cell.label}: the weld is violated by {r:.3e} at q0 (relpose)")
    return r


def rot_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector of R (angle < π)."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    a = math.acos(c)
    return 0.5 * w * (a / math.sin(a) if a > 1e-8 else 1.0 + a * a / 6.0)


def check_spring_law(cell: Cell, seed: int = 1) -> float:
    """The plugin's generalised force at a perturbed, moving state against the testbed's
    `Spring` written out here in numpy from the set-up's rest poses (relative error)."""
    m, setup = cell.m, cell.setup
    rng = np.random.default_rng(seed)
    d = cell.data()
    d.qpos[:] = cell.q0() + 0.01 * rng.standard_normal(m.nq)
    d.qvel[:] = 0.1 * rng.standard_normal(m.nv)
    mujoco.mj_forward(m, d)
    a1, a2 = setup["arms"]
    p_r = qmat(a1["ee_quat_wxyz"]).T @ (np.asarray(a2["ee_xyz"]) - np.asarray(a1["ee_xyz"]))
    R_r = qmat(a1["ee_quat_wxyz"]).T @ qmat(a2["ee_quat_wxyz"])
    R_a0 = qmat(half_rotation(qmul(qconj(a1["ee_quat_wxyz"]), a2["ee_quat_wxyz"])))
    K = np.asarray(setup["spring_stiffness"])
    D = np.asarray(setup["spring_damping"])
    J, pose = [], []
    for k in range(2):
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jp, jr, cell.ee[k])
        J.append(np.vstack([jp, jr]))
        pose.append((d.site_xpos[cell.ee[k]].copy(), d.site_xmat[cell.ee[k]].reshape(3, 3).copy()))
    (p1, R1), (p2, R2) = pose
    v1, v2 = J[0] @ d.qvel, J[1] @ d.qvel
    arm = R1 @ p_r
    dp = p2 - p1 - arm
    dth = R1 @ rot_log(R1.T @ R2 @ R_r.T)
    dpd = v2[:3] - v1[:3] - np.cross(v1[3:], arm)
    dthd = v2[3:] - v1[3:]
    Ra = R1 @ R_a0
    lt = K[:3] * (Ra.T @ dp) + D[:3] * (Ra.T @ dpd)
    lr = K[3:] * (Ra.T @ dth) + D[3:] * (Ra.T @ dthd)
    f2, m2 = Ra @ lt, Ra @ lr
    h1 = np.concatenate([-f2, -m2 - np.cross(p2 - p1, f2)])
    h2 = np.concatenate([f2, m2])
    want = -(J[0].T @ h1 + J[1].T @ h2)
    got = d.qfrc_passive.copy()
    rel = float(np.max(np.abs(got - want)) / np.max(np.abs(want)))
    if rel > 1e-9:
        raise CheckFailed(f"{cell.label}: plugin force differs from the spring law by {rel:.3e}")
    return rel


def spring_state(cell: Cell, d) -> np.ndarray:
    adr = cell.m.plugin_stateadr[0]
    return d.plugin_state[adr : adr + 6].copy()


# ------------------------------------------------------------------------------------------------
# runs


def internal_force(cell: Cell, d) -> float:
    """½‖h1 − h2‖ (force part) at the state in d (after mj_forward): from the object's
    generalised force on arm 2 (constraint + passive) back to the wrench w at ee2's origin,
    least squares through ee2's Jacobian; h2 = −w and h1 = −m g − h2 give ‖½ m g − w‖."""
    m = cell.m
    jp = np.zeros((3, m.nv))
    jr = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, jr, cell.ee[1])
    v = cell.vadr[1]
    J = np.vstack([jp[:, v], jr[:, v]])
    q = (d.qfrc_constraint + d.qfrc_passive)[v]
    w, *_ = np.linalg.lstsq(J.T, q, rcond=None)
    mass = cell.setup["object_mass"]
    g = np.asarray(cell.setup["gravity"])
    return float(np.linalg.norm(0.5 * mass * g - w[:3]))


def configure(cell: Cell, setting) -> None:
    _, _, weld, integrator, _ = setting
    cell.m.opt.integrator = integrator
    if weld is not None:
        cell.m.eq_solref[0] = weld[0]
        cell.m.eq_solimp[0] = weld[1]


def episodes(steps: int, episode: int) -> list[int]:
    """`steps` cut into episodes of `episode` steps (0: one run)."""
    if episode <= 0:
        return [steps]
    return [episode] * (steps // episode) + ([steps % episode] if steps % episode else [])


def time_mujoco(
    cell: Cell, steps: int, episode: int, from_python: bool = False
) -> tuple[float, np.ndarray]:
    """Warm-up of steps/10, then `steps` timed steps, µs/step. With `episode` > 0 every
    episode (warm-up ones too) starts at rest at q0; the reset is not timed. With 0, one run
    continues from the warm-up, as ours do. An episode is one `mj_step(m, d, nstep=n)`
    (MuJoCo's own C loop) or, `from_python`, n calls of `mj_step(m, d)` from a Python loop."""
    m = cell.m
    d = cell.data()

    def run(n: int) -> None:
        if from_python:
            for _ in range(n):
                mujoco.mj_step(m, d)
        else:
            mujoco.mj_step(m, d, nstep=n)

    for n in episodes(max(steps // 10, 1), episode):
        cell.reset(d)
        run(n)
    total = 0.0
    for n in episodes(steps, episode):
        if episode > 0:
            cell.reset(d)
        t0 = time.perf_counter()
        run(n)
        total += time.perf_counter() - t0
    return total * 1e6 / steps, d.qpos.copy()


def replay(cell: Cell, steps: int, episode: int, qpos_timed: np.ndarray) -> dict:
    """The timed run again, step by step (untimed): closure residual after every timed step,
    largest |q − q0|, solver iterations, internal force at the end. MuJoCo is deterministic:
    the final qpos must equal the timed run's bit for bit."""
    m = cell.m
    d = cell.data()
    p0, q0 = cell.rel(d)
    qpos0 = cell.q0()
    for n in episodes(max(steps // 10, 1), episode):
        cell.reset(d)
        mujoco.mj_step(m, d, nstep=n)
    worst_m = worst_r = drift = 0.0
    iters = []
    for n in episodes(steps, episode):
        if episode > 0:
            cell.reset(d)
        for _ in range(n):
            mujoco.mj_step(m, d)
            iters.append(int(d.solver_niter[0]))
            mujoco.mj_kinematics(m, d)
            p, q = cell.rel(d)
            # rest⁻¹ (X1⁻¹ X2), as crates/sim/src/object.rs
            e_p = qmat(q0).T @ (p - p0)
            e_q = qmul(qconj(q0), q)
            worst_m = max(worst_m, float(np.linalg.norm(e_p)))
            worst_r = max(worst_r, qangle(e_q))
            drift = max(drift, float(np.max(np.abs(d.qpos - qpos0))))
    same = bool(np.array_equal(d.qpos, qpos_timed))
    mujoco.mj_forward(m, d)
    return {
        "closure_m": worst_m,
        "closure_rad": worst_r,
        "drift_q": drift,
        "qvel_max_end": float(np.max(np.abs(d.qvel))),
        "internal_force_n": internal_force(cell, d),
        "solver_iter_mean": float(np.mean(iters)),
        "replay_matches_timed": same,
    }


def check_summary(ch: dict) -> str:
    """One line of the checks of one case: the worst of each kind."""
    fk = [v for k, x in ch.items() if k.startswith("fk") for v in x.values()]
    m = [v for k, x in ch.items() if k.startswith("M_rel") for v in x.values()]
    out = [
        f"ee FK ≤ {max(x[0] for x in fk):.1e} m / {max(x[1] for x in fk):.1e} rad",
        f"M(q0) ≤ {max(m):.1e} relative",
    ]
    pin = ch.get("pinocchio", {})
    if "skipped" in pin:
        out.append(f"Pinocchio {pin['skipped']}")
    elif pin:
        out.append(
            "Pinocchio FK ≤ "
            f"{max(v['fk_m'] for v in pin.values()):.1e} m / "
            f"{max(v['fk_rad'] for v in pin.values()):.1e} rad, "
            f"M ≤ {max(v['M_rel'] for v in pin.values()):.1e}"
        )
    if "object_centre_m" in ch:
        out.append(f"object centre {ch['object_centre_m']:.1e} m")
    w = [v for k, v in ch.items() if k.startswith("weld_residual")]
    if w:
        out.append(f"weld at q0 ≤ {max(w):.1e}")
    sp = [v for k, v in ch.items() if k.startswith("spring_wrench")]
    if sp:
        out.append(f"spring at q0 ≤ {max(sp):.1e} N")
    law = [v for k, v in ch.items() if k.startswith("spring_law")]
    if law:
        out.append(f"plugin vs spring law (perturbed, moving) ≤ {max(law):.1e} relative")
    b = ch.get("bodies", {})
    out.append("bodies " + " → ".join(f"{v} {k}" for k, v in b.items()))
    return "; ".join(out)


def integrator_name(i) -> str:
    return {
        mujoco.mjtIntegrator.mjINT_EULER: "Euler",
        mujoco.mjtIntegrator.mjINT_IMPLICITFAST: "implicitfast",
    }[i]


# ------------------------------------------------------------------------------------------------
# table


def stats(v):
    return min(v), statistics.median(v), max(v)


def fmt_e(x):
    return f"{x:.1e}"


def times(rounds: list, case: str, key: str) -> list:
    """µs/step of the rounds of row `key` of `case` that did not fail."""
    return [
        r["us_per_step"] for r in rounds
        if r["case"] == case and r["key"] == key and "error" not in r
    ]


def ratios(rounds: list, cases: list, base: dict) -> dict:
    """Per case, each row's µs/step over that of the row `base[case]`: median over median and
    minimum over minimum (rows that failed in every round have none)."""
    out = {}
    for case in cases:
        bmin, bmed, _ = stats(times(rounds, case, base[case]))
        rows = {}
        for key in dict.fromkeys(r["key"] for r in rounds if r["case"] == case):
            v = times(rounds, case, key)
            if v:
                lo, med, _ = stats(v)
                rows[key] = {"median": med / bmed, "min": lo / bmin}
        out[case] = {"base": base[case], "rows": rows}
    return out


def table(rounds: list, cases: list, primary: dict, ratio: dict, setups: dict) -> str:
    lines = [
        "| case | plant | µs/step min / median / max | ÷ fused (median) | ÷ fused (min) "
        "| ÷ unfused (min) | closure m | closure rad | h_int N | max \\|q − q0\\| |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    notes: list[str] = []

    def note(text: str) -> str:
        if text not in notes:
            notes.append(text)
        return f"[{notes.index(text) + 1}]"

    for case in cases:
        rigid = setups[case]["object"] == "rigid"
        rs = [r for r in rounds if r["case"] == case]
        umin = min(times(rounds, case, primary[case]))
        for key in dict.fromkeys(r["key"] for r in rs):
            allr = [r for r in rs if r["key"] == key]
            sel = [r for r in allr if "error" not in r]
            failed = [r["error"] for r in allr if "error" in r]
            name = key + (" ←" if key == ratio[case]["base"] else "")
            if not sel:
                lines.append(
                    f"| {case} | {name} | failed in all {len(failed)} rounds "
                    f"{note(f'{case}, {key}: {failed[-1]}')} | | | | | | | |"
                )
                continue
            if failed:
                mark = note(f"{case}, {key}: {failed[-1]}")
                name += f" (failed in {len(failed)} of {len(allr)} rounds {mark})"
            fallback = [r for r in sel if "fallback" in r]
            if fallback:
                n, why = fallback[-1]["fallback"].split("; ", 1)
                mark = note(f"{case}, {key}: {why}")
                name += f" ({n} in {len(fallback)} of {len(sel)} rounds {mark})"
            lo, med, hi = stats([r["us_per_step"] for r in sel])
            if rigid or sel[0]["plant"] == "mujoco":
                cm = fmt_e(max(r["closure_m"] for r in sel))
                cr = fmt_e(max(r["closure_rad"] for r in sel))
                if not rigid:
                    cm, cr = f"({cm})", f"({cr})"
            else:
                cm = cr = "—"
            f = sel[-1]["internal_force_n"]
            drift = fmt_e(max(r["drift_q"] for r in sel)) if "drift_q" in sel[0] else "—"
            x = ratio[case]["rows"][key]
            lines.append(
                f"| {case} | {name} | {lo:.2f} / {med:.2f} / {hi:.2f} | {x['median']:.2f} "
                f"| {x['min']:.2f} | {lo / umin:.2f} | {cm} | {cr} | {f:.1f} | {drift} |"
            )
    if notes:
        lines.append("")
        lines += [f"[{i + 1}] {t}" for i, t in enumerate(notes)]
    lines.append("")
    for case in cases:
        over = "fused" if ratio[case]["base"] != primary[case] else ratio[case]["base"]
        x = ratio[case]["rows"].get("ours: reference")
        if x:
            lines.append(
                f"{case}: ours: reference ÷ {over} = {x['min']:.2f} (min over min; median over "
                f"median {x['median']:.2f}) (goal ≤ 0.5)"
            )
        else:
            lines.append(f"{case}: ours: reference failed in every round")
    return "\n".join(lines)


def named(keys: dict) -> str:
    """{case: row key} as "row key (case, case); …"."""
    by: dict = {}
    for case, key in keys.items():
        by.setdefault(key, []).append(case)
    return "; ".join(f"{key} ({', '.join(cs)})" for key, cs in by.items())


# ------------------------------------------------------------------------------------------------


def cpu_model() -> str | None:
    """/proc/cpuinfo's "model name" (None where there is none)."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return None
    return next((ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("model name")), None)


def shown(p: Path) -> str:
    p = p.resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds (default 5)")
    ap.add_argument(
        "--steps", type=int, default=20000, help="timed 1 ms steps per run (default 20000)"
    )
    ap.add_argument(
        "--cases", default=",".join(CASES), help="comma-separated cases (default: all four)"
    )
    ap.add_argument(
        "--episode",
        type=int,
        default=1000,
        help="MuJoCo: restart from rest at q0 every this many steps (default 1000 = 1 s; 0: one "
        "continuous run; the held rest is unstable without friction, see docs/guide/performance.md)",
    )
    ap.add_argument(
        "--bin", default=str(ROOT / "target/release/run-scenario"), help="our run-scenario"
    )
    ap.add_argument(
        "--cell", default="cell",
        help="the cell, as `run-scenario bench --cell` takes it (default: the thesis' cell; "
        "`panda-cell`, `mixed-cell`: URDF arms)",
    )
    ap.add_argument(
        "--squeeze", type=float, default=None,
        help="the rigid cases' squeeze, N, as `run-scenario bench --squeeze` (default: its own)",
    )
    ap.add_argument(
        "--plugin",
        default=str(ROOT / "target/peers/libtestbed_spring.so"),
        help="the spring plugin (run.sh builds it); without it the soft weld stands in",
    )
    ap.add_argument(
        "--out", default=str(ROOT / "target/peers/peers.json"), help="raw rounds, JSON"
    )
    args = ap.parse_args(argv)
    global OURS_EPISODE
    OURS_EPISODE = args.episode
    CELL_ARGS[:] = ["--cell", args.cell] + ([] if args.squeeze is None else
                                            ["--squeeze", str(args.squeeze)])
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    for c in cases:
        if c not in CASES:
            ap.error(f"--cases: unknown case {c!r} (one of {', '.join(CASES)})")
    if args.rounds < 1 or args.steps < 1:
        ap.error("--rounds and --steps: 1 or more")

    load_start = os.getloadavg()
    args.bin, args.plugin, args.out = (
        str(Path(x).resolve()) for x in (args.bin, args.plugin, args.out)
    )
    out_dir = Path(args.out).parent
    out_dir.mkdir(parents=True, exist_ok=True)
    os.chdir(out_dir)  # MuJoCo writes MUJOCO_LOG.TXT, if it warns, to the cwd
    binary, bin_id = snapshot_binary(Path(args.bin), out_dir)

    plugin_ok = Path(args.plugin).is_file()
    if plugin_ok:
        mujoco.mj_loadPluginLibrary(str(args.plugin))
    else:
        print(f"note: {args.plugin} missing: the soft weld stands in", file=sys.stderr)

    print(f"set-up from {shown(Path(args.bin))} ({bin_id})", file=sys.stderr)
    try:
        first = run_ours(binary, 1000, cases)
    except OursFailed as e:
        print(f"run-scenario bench failed on the set-up run: {e}", file=sys.stderr)
        return 3
    setups = {s["case"]: s for s in first["setups"]}
    built, checks, primary, base = {}, {}, {}, {}
    for c in cases:
        built[c], checks[c] = build_case(setups[c], plugin_ok)
        keys = {f"MuJoCo {s[0]}, {integrator_name(s[3])}" for s in built[c]["settings"]}
        for s in built[c]["settings"]:
            if s[4]:
                primary[c] = f"MuJoCo {s[0]}, {integrator_name(s[3])}"
                # the ratios' base: the same setting fused (the soft weld, without the plugin, has
                # no fused twin and is its own base)
                fused = f"MuJoCo {s[0]}{FUSED}, {integrator_name(s[3])}"
                base[c] = fused if fused in keys else primary[c]
        print(f"checked {c}: {check_summary(checks[c])}", file=sys.stderr)

    rounds, replays = [], {}
    for rnd in range(args.rounds):
        for c in cases:
            ours, errors = run_ours_case(binary, args.steps, c)
            for r in ours:
                row = dict(r)
                row.update({"round": rnd, "case": c, "key": our_key(r)})
                row.setdefault("steps", args.steps)
                rounds.append(row)
            for key, err in errors.items():
                rounds.append({"round": rnd, "case": c, "key": key, "plant": "ours", "error": err})
            for s in built[c]["settings"]:
                cell = built[c]["models"][s[1]]
                configure(cell, s)
                key = f"MuJoCo {s[0]}, {integrator_name(s[3])}"
                us, qpos = time_mujoco(cell, args.steps, args.episode)
                if (c, key) not in replays:
                    replays[(c, key)] = replay(cell, args.steps, args.episode, qpos)
                    if not replays[(c, key)]["replay_matches_timed"]:
                        print(f"warning: {c} {key}: replay differs from the timed run",
                              file=sys.stderr)
                rp = replays[(c, key)]
                row = {
                    "round": rnd,
                    "case": c,
                    "key": key,
                    "plant": "mujoco",
                    "setting": s[0],
                    "integrator": integrator_name(s[3]),
                    "solref": list(cell.m.eq_solref[0]) if cell.m.neq else None,
                    "solimp": list(cell.m.eq_solimp[0]) if cell.m.neq else None,
                    "us_per_step": us,
                    "from_python": False,
                    "closure_m": rp["closure_m"],
                    "closure_rad": rp["closure_rad"],
                    "internal_force_n": rp["internal_force_n"],
                    "drift_q": rp["drift_q"],
                    "solver_iter_mean": rp["solver_iter_mean"],
                    "episode": args.episode,
                    "steps": args.steps,
                }
                rounds.append(row)
                if s[4]:
                    # the same model and episodes, one mj_step call per step from Python: the
                    # same steps, so the C loop's replay stands for it
                    us, qpos_py = time_mujoco(cell, args.steps, args.episode, from_python=True)
                    if not np.array_equal(qpos_py, qpos):
                        print(f"warning: {c} {key}: the Python loop ends elsewhere than the C "
                              "loop", file=sys.stderr)
                    rounds.append(
                        dict(row, key=key + FROM_PYTHON, us_per_step=us, from_python=True)
                    )
        print(f"round {rnd + 1}/{args.rounds} done", file=sys.stderr)
    load_end = os.getloadavg()

    machine = first["machine"]
    head = [
        f"cell: {args.cell} ({', '.join(a['model'] for a in setups[cases[0]]['arms'])})"
        + ("" if args.squeeze is None else f", rigid cases squeezed by {args.squeeze:g} N"),
        f"{args.rounds} interleaved rounds of {args.steps} steps of "
        f"{setups[cases[0]]['dt'] * 1e3:g} ms, each after {max(args.steps // 10, 1)} warm-up steps",
        f"machine: {machine}; load average (1/5/15 min) at start "
        f"{load_start[0]:.2f} / {load_start[1]:.2f} / {load_start[2]:.2f}, at end "
        f"{load_end[0]:.2f} / {load_end[1]:.2f} / {load_end[2]:.2f}",
        f"MuJoCo {mujoco.__version__} (Python {platform.python_version()}), "
        f"run-scenario {bin_id}",
        "MuJoCo is timed as mj_step(m, d, nstep=n) per episode (MuJoCo's own C loop, no Python "
        "between steps), except the rows '…" + FROM_PYTHON + "': the unfused primary model, the "
        "same episodes and warm-up, mj_step(m, d) called once per step from a Python for loop",
        "÷ fused: this row's µs/step over that of the row marked ←, MuJoCo's primary setting "
        "compiled with fusestatic on where there is one (its fastest honest form of the cell), "
        f"median over median, min over min: {named(base)}",
        "÷ unfused (min): this row's minimum µs/step over that of the primary setting with "
        f"fusestatic off, stepped in C: {named(primary)}",
        "closure: largest |X1⁻¹X2 vs rest| over the timed steps (MuJoCo: every step, replayed); "
        "compliant cases, MuJoCo in brackets: the same measure, i.e. the spring's deflection "
        "(ours do not measure it there: —); h_int: ½‖f1 − f2‖ at the end; "
        "max |q − q0|: MuJoCo's largest joint excursion from q0 over the timed steps (rad, m)",
        (
            f"MuJoCo runs in episodes of {args.episode} steps, each from rest at q0 (reset "
            "untimed): the held rest is an unstable equilibrium without friction (docs/guide/performance.md)"
            if args.episode > 0
            else "MuJoCo runs continuously, as ours (--episode 0)"
        ),
    ]
    ratio = ratios(rounds, cases, base)
    text = "\n".join(head) + "\n\n" + table(rounds, cases, primary, ratio, setups)
    print(text)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(
        json.dumps(
            {
                "machine": machine,
                "cpu_model": cpu_model(),
                "logical_cores": os.cpu_count(),
                "kernel": platform.release(),
                "cell": args.cell,
                "squeeze_n": args.squeeze,
                "mujoco": mujoco.__version__,
                "run_scenario": bin_id,
                "rounds_n": args.rounds,
                "steps": args.steps,
                "load_start": load_start,
                "load_end": load_end,
                "primary": primary,
                "ratios": ratio,
                "checks": checks,
                "replays": {f"{c} | {k}": v for (c, k), v in replays.items()},
                "rounds": rounds,
                "setups": [setups[c] for c in cases],
                "table": text,
            },
            indent=1,
            default=float,
        )
    )
    print(f"\nraw rounds: {shown(Path(args.out))}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except CheckFailed as e:
        print(f"CHECK FAILED: {e}", file=sys.stderr)
        sys.exit(2)
