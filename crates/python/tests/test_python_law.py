"""A law written in Python, run through `Scenario.run(controller=...)`, is the Rust law: the
joint-space filtering (4.5) with α = 0.5 and the internal-force loop (4.26), re-implemented in
`laws.py` from the package's kinematics and kinetostatics, give the Rust law's trajectories on
both plants to 1e-9, and the steady state of the predictor within 1 %."""

import numpy as np
import pytest

import coop_testbed as ct
from laws import JointSpaceFiltering

CASES = [
    # (overrides on every variant, variant, what it is)
    ({"controller.alpha": 0.5}, "joint-a1", "(4.5), alpha = 0.5, compliant object"),
    ({}, "joint-a1-loop", "(4.26), alpha = 1, compliant object"),
    ({}, "joint-a05-loop", "(4.26) with (4.5), alpha = 0.5, compliant object"),
    ({"controller.alpha": 0.5}, "joint-a1-rigid", "(4.5), alpha = 0.5, rigid object"),
]
PLANTS = ["reference", "rapier"]
# The trajectory (q, q̇: rad, rad/s) to 1e-9; forces and torques (hundreds of N, N·m, the rigid
# object's constraint wrenches among them) to 1e-9 of their largest value over the run.
TRAJECTORY = ["q", "qd"]
EFFORTS = ["wrench_true", "tau"]


@pytest.fixture(scope="module")
def compress():
    return ct.Scenario.load("compress-5mm")


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("sets,variant,what", CASES)
def test_python_law_is_the_rust_law(compress, plant, sets, variant, what):
    sc = compress.set(sets, variants=[variant]) if sets else compress
    rust = sc.run(variant, plant=plant)
    law = JointSpaceFiltering(sc.planar_cell(variant), sc.gains(variant))
    law.calls = -1  # reset() must run before the first tick
    py = sc.run(variant, plant=plant, controller=law)
    ticks = len(rust.signals["t"])
    assert law.calls == ticks > 0
    np.testing.assert_array_equal(py.signals["t"], rust.signals["t"])
    for key in TRAJECTORY + EFFORTS:
        for arm in range(2):
            a, b = py.signals[key][arm], rust.signals[key][arm]
            err = np.max(np.abs(a - b))
            scale = 1.0 if key in TRAJECTORY else max(1.0, np.max(np.abs(b)))
            assert err <= 1e-9 * scale, f"{what}, {plant}: {key} of arm {arm + 1} differs by {err:.3e}"
    h_py, h_rust = py.signals["h_int_world"], rust.signals["h_int_world"]
    err = np.max(np.abs(h_py - h_rust))
    assert err <= 1e-9 * max(1.0, np.max(np.abs(h_rust))), f"{what}, {plant}: h_int differs by {err:.3e}"

    # The Python run's steady state against the predictor's equilibrium (the summary's own).
    s = py.summary
    assert s["settled"], what
    got, want = s["steady_state"]["internal_force_planar"], s["predicted"]["internal_force_planar"]
    assert want == sc.predict(variant)["internal_force_planar"]
    # f_int,x and mu_int,z within 1 %; f_int,y (≈ 0) within 1 % of the force's size.
    assert abs(got[0] - want[0]) <= 0.01 * abs(want[0]), (what, plant, got, want)
    assert abs(got[2] - want[2]) <= 0.01 * abs(want[2]), (what, plant, got, want)
    assert abs(got[1] - want[1]) <= 0.01 * abs(want[0]), (what, plant, got, want)


def test_a_plain_function_is_a_law(compress):
    cell = compress.planar_cell("joint-a1")
    law = JointSpaceFiltering(cell, compress.gains("joint-a1"))
    seen = []

    def f(m):
        seen.append(m.time)
        assert isinstance(m, ct.Measurement)
        assert m.q[0].shape == (3,) and m.wrench[1].shape == (6,) and m.reference.shape == (6,)
        return np.stack(law(m))  # a (2, 3) array is two torque vectors too

    r = compress.run("joint-a1", plant="reference", duration=0.1, controller=f)
    np.testing.assert_allclose(seen, r.signals["t"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.diff(seen), ct.CONTROL_PERIOD, rtol=0, atol=1e-12)


@pytest.mark.parametrize("scenario", ["panda-squeeze", "mixed-squeeze"])
@pytest.mark.parametrize("variant", ["joint-a05-loop", "joint-a1-rigid"])
def test_a_python_law_holds_an_object_with_urdf_arms(scenario, variant):
    """The same Python law on cells of URDF arms (panda-squeeze: two Franka Pandas, their
    planar joints 2, 4, 6; mixed-squeeze: a Panda and a UR5, each arm with its own gains) is
    the Rust law there too, on the reference plant."""
    sc = ct.Scenario.load(scenario)
    # Two different arms, two lists of gains (the law must take each arm's).
    assert np.asarray(sc.gains(variant)["k_p"]).shape == ((2, 3) if scenario == "mixed-squeeze" else (3,))
    rust = sc.run(variant, plant="reference", duration=2.0)
    py = sc.run(variant, plant="reference", duration=2.0,
                controller=JointSpaceFiltering(sc.planar_cell(variant), sc.gains(variant)))
    for key in TRAJECTORY:
        for arm in range(2):
            err = np.max(np.abs(py.signals[key][arm] - rust.signals[key][arm]))
            assert err <= 1e-9, f"{scenario} {variant}: {key} of arm {arm + 1} differs by {err:.3e}"
    assert py.summary["settled"] == rust.summary["settled"]
