"""`Model` against the CLI's `model --json` (the same Rust functions, so to 1e-12) and against
Pinocchio (an independent implementation, from the same URDFs, armature from the URDF's
rotor inertia and gear ratio)."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import coop_testbed as ct

RNG = np.random.default_rng(7)
ROBOTS = ["smart3s_6ax", "smart3s_7ax"]


def close(a, b, tol=1e-12):
    """max |a − b| ≤ tol · max(1, max |b|): 1e-12 relative to the quantity's scale (torques of
    hundreds of N·m carry round-off of a few 1e-14 in either implementation)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    err = np.max(np.abs(a - b))
    assert err <= tol * max(1.0, np.max(np.abs(b))), f"max error {err:.3e}"


def configurations(model, n=5):
    qs = RNG.uniform(-1.5, 1.5, size=(n, model.dof))
    if model.name == "smart3s_7ax":
        qs[:, 0] = RNG.uniform(0.0, 0.8, size=n)  # the slide, m
    return qs


@pytest.mark.parametrize("robot", ROBOTS + ["panda", "ur5", "xarm7"])
def test_model_equals_cli(robot, cli):
    model = ct.Model.load(robot)
    for q in configurations(model):
        for frame in ["ee", "flange"] if robot in ROBOTS else [model.default_frame]:
            ref = cli("model", robot, "--q", ",".join(repr(float(x)) for x in q),
                      "--frame", frame, "--json", json_out=True)
            assert ref["joint_names"] == model.joint_names
            np.testing.assert_allclose(model.fk(q, frame), ref["pose"], rtol=0, atol=1e-12)
            np.testing.assert_allclose(model.jacobian(q, frame), ref["jacobian"], rtol=0, atol=1e-12)
            np.testing.assert_allclose(model.gravity(q), ref["gravity"], rtol=0, atol=1e-12)
            np.testing.assert_allclose(model.mass_matrix(q), ref["mass_matrix"], rtol=0, atol=1e-12)


def pinocchio_model(path):
    pin = pytest.importorskip("pinocchio")
    pm = pin.buildModelFromUrdf(path)
    # Reflected motor inertia: rotor inertia × gear ratio², per joint (the URDF's transmissions).
    ns = {"drake": "http://drake.mit.edu"}
    tree = ET.parse(path)
    for tr in tree.getroot().iter("transmission"):
        joint = tr.find("joint").get("name")
        act = tr.find("actuator")
        rotor = act.find("drake:rotor_inertia", ns)
        ratio = act.find("drake:gear_ratio", ns)
        if rotor is None or ratio is None:
            continue
        jid = pm.getJointId(joint)
        pm.armature[pm.joints[jid].idx_v] = float(rotor.get("value")) * float(ratio.get("value")) ** 2
    return pin, pm


@pytest.mark.parametrize("robot", ROBOTS)
def test_model_equals_pinocchio(robot):
    model = ct.Model.load(robot)
    pin, pm = pinocchio_model(model.path)
    assert [pm.names[i] for i in range(1, pm.njoints)] == model.joint_names
    agrees_with_pinocchio(pin, model, pm, "ee", configurations(model))


def agrees_with_pinocchio(pin, model, pm, frame, qs):
    """fk and J of `frame`, g, M and RNEA of `model` equal Pinocchio's `pm` at every q of `qs`."""
    data = pm.createData()
    fid = pm.getFrameId(frame)
    for q in qs:
        qd = RNG.normal(size=model.dof)
        qdd = RNG.normal(size=model.dof)
        pin.forwardKinematics(pm, data, q)
        pin.updateFramePlacements(pm, data)
        close(model.fk(q, frame), data.oMf[fid].homogeneous)
        j = pin.computeFrameJacobian(pm, data, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        close(model.jacobian(q, frame), j)
        close(model.gravity(q), pin.computeGeneralizedGravity(pm, data, q))
        m = pin.crba(pm, data, q)
        close(model.mass_matrix(q), np.triu(m) + np.triu(m, 1).T)
        close(model.rnea(q, qd, qdd), pin.rnea(pm, data, q, qd, qdd))


# The URDF arms of example-robot-data (models/<name>/arm.toml): the chain from the root link to
# the tip, every other moving joint held. Pinocchio reads the whole URDF; its reduced model locks
# the same joints at the same positions (a mimic joint at multiplier × master + offset).
URDF_ARMS = {
    "panda": ("panda_hand_tcp", {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}),
    "ur5": ("tool0", {}),
    "xarm7": ("link_eef", {}),
}


def within_limits(pm, n):
    """n configurations drawn inside Pinocchio's joint limits (the URDF's)."""
    lo = np.maximum(pm.lowerPositionLimit, -np.pi)
    hi = np.minimum(pm.upperPositionLimit, np.pi)
    return RNG.uniform(lo, hi, size=(n, pm.nq))


@pytest.mark.parametrize("robot", sorted(URDF_ARMS))
def test_urdf_arm_equals_pinocchio_reduced_model(robot):
    pin = pytest.importorskip("pinocchio")
    tip, held = URDF_ARMS[robot]
    model = ct.Model.load(robot)
    assert model.default_frame == tip
    full = pin.buildModelFromUrdf(model.urdf)
    q_ref = pin.neutral(full)
    locked = []
    for name, value in held.items():
        jid = full.getJointId(name)
        locked.append(jid)
        q_ref[full.joints[jid].idx_q] = value
    pm = pin.buildReducedModel(full, locked, q_ref)
    assert [pm.names[i] for i in range(1, pm.njoints)] == model.joint_names
    agrees_with_pinocchio(pin, model, pm, tip, within_limits(pm, 100))
