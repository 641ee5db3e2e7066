"""Every mistake a user can make gives a Python exception with a clear message (the file,
argument or field, and the reason), never a crash of the interpreter; the interpreter goes on."""

import traceback

import numpy as np
import pytest

import coop_testbed as ct


@pytest.fixture(scope="module")
def sc():
    return ct.Scenario.load("compress-5mm")


def zeros(m):
    return [np.zeros(3), np.zeros(3)]


INPUT = [
    ("unknown scenario", lambda sc: ct.Scenario.load("no-such"), ["no-such", "compress-5mm"]),
    ("unknown key", lambda sc: sc.set({"controller.nope": 1}), ["compress-5mm.toml", "controller.nope", "unknown field"]),
    ("wrong type", lambda sc: sc.set({"controller.alpha": "x"}), ["controller.alpha", "invalid type"]),
    ("out of range", lambda sc: sc.set({"controller.alpha": 2.0}), ["controller.alpha", "outside [0, 1]"]),
    ("no TOML form", lambda sc: sc.set({"controller.alpha": None}), ["controller.alpha", "NoneType"]),
    ("unknown variant to keep", lambda sc: sc.set({}, variants=["nope"]), ["`nope`", "joint-a1"]),
    ("unknown variant", lambda sc: sc.run("nope"), ["`nope`", "joint-a1", "leader-follower"]),
    ("unknown plant", lambda sc: sc.run("joint-a1", plant="mujoco"), ["mujoco", "rapier", "reference"]),
    ("bad duration", lambda sc: sc.run("joint-a1", duration=-1.0), ["duration", "> 0"]),
    ("bad logs", lambda sc: sc.run("joint-a1", duration=0.1, logs=42), ["logs", "int"]),
    ("not a law", lambda sc: sc.run("joint-a1", controller=42), ["controller", "callable", "int"]),
    ("a law on a kinematic variant", lambda sc: ct.Scenario.load("clik-singular").run("thesis", controller=zeros),
     ["clik-singular.toml", "controller.kind", "kinematic"]),
    ("unknown model", lambda sc: ct.Model.load("nope"), ["nope", "smart3s_6ax"]),
    ("wrong q length", lambda sc: ct.Model.load("smart3s_6ax").fk([0.0] * 5), ["q", "expected 6", "got 5", "joint6"]),
    ("non-finite q", lambda sc: ct.Model.load("smart3s_6ax").gravity([0, 0, np.nan, 0, 0, 0]), ["q[2]", "not finite"]),
    ("unknown frame", lambda sc: ct.Model.load("smart3s_6ax").jacobian([0.0] * 6, "hand"), ["hand", "ee", "flange"]),
    ("filter alpha", lambda sc: ct.Grasp([0, 0, 0], [0, 0, 1]).filter(1.5, np.zeros(12)), ["alpha", "1.5"]),
    ("filter shape", lambda sc: ct.Grasp([0, 0, 0], [0, 0, 1]).filter(0.5, np.zeros(11)), ["x", "12 numbers", "got 11"]),
    ("unknown sweep", lambda sc: ct.sweep("nope"), ["nope", "alpha-kf"]),
]


@pytest.mark.parametrize("name,call,words", INPUT, ids=[c[0] for c in INPUT])
def test_input_errors(sc, name, call, words):
    with pytest.raises(ct.InputError) as e:
        call(sc)
    text = str(e.value)
    for w in words:
        assert w in text, f"{name}: `{w}` not in: {text}"
    assert isinstance(e.value, ValueError)


def law_raises(m):
    return [np.zeros(3), 1.0 / (m.time * 0)]


class ResetRaises:
    def reset(self):
        raise RuntimeError("the law's reset failed")

    def __call__(self, m):
        return zeros(m)


LAW = [
    ("wrong length", lambda m: [np.zeros(3), np.zeros(4)], ["arm 2", "4 torques", "expected 3"]),
    ("NaN torque", lambda m: [np.array([0.0, np.nan, 0.0]), np.zeros(3)], ["arm 1", "torque 1", "NaN"]),
    ("infinite torque", lambda m: [np.zeros(3), np.array([0, 0, np.inf])], ["arm 2", "torque 2", "inf"]),
    ("list of strings", lambda m: [["a", "b", "c"], [1, 2, 3]], ["arm 1", "expected 3 torques", "list"]),
    ("returns None", lambda m: None, ["two torque vectors", "NoneType"]),
    ("one flat list", lambda m: [1.0, 2.0, 3.0], ["two torque vectors", "length 3"]),
    ("a dict", lambda m: {"arm1": np.zeros(3)}, ["two torque vectors", "dict"]),
]


@pytest.mark.parametrize("name,law,words", LAW, ids=[c[0] for c in LAW])
def test_bad_answers(sc, name, law, words):
    with pytest.raises(ct.ControllerError) as e:
        sc.run("joint-a1", plant="reference", duration=0.1, controller=law)
    text = str(e.value)
    assert "t = 0.0000 s" in text
    for w in words:
        assert w in text, f"{name}: `{w}` not in: {text}"


def test_a_law_that_raises_stops_the_run_with_its_traceback(sc):
    with pytest.raises(ct.ControllerError) as e:
        sc.run("joint-a1", plant="rapier", duration=0.1, controller=law_raises)
    assert "ZeroDivisionError" in str(e.value) and "t = 0.0000 s" in str(e.value)
    cause = e.value.__cause__
    assert isinstance(cause, ZeroDivisionError)
    tb = "".join(traceback.format_exception(cause))
    assert "law_raises" in tb and "1.0 / (m.time * 0)" in tb


def test_a_reset_that_raises(sc):
    with pytest.raises(ct.ControllerError) as e:
        sc.run("joint-a1", duration=0.1, controller=ResetRaises())
    assert "reset()" in str(e.value)
    assert isinstance(e.value.__cause__, RuntimeError)


def test_a_law_failing_late_reports_its_time(sc):
    def law(m):
        if m.time > 0.05:
            return [np.zeros(2), np.zeros(3)]
        return zeros(m)

    with pytest.raises(ct.ControllerError, match=r"t = 0\.0520 s: arm 1: 2 torques, expected 3"):
        sc.run("joint-a1", plant="reference", duration=0.1, controller=law)


def test_unreachable_reference(sc):
    with pytest.raises(ct.ControllerError, match="unreachable"):
        sc.planar_cell("joint-a1").inverse_kinematics([5.0, 5.0, 0.0, 0.1, 0.0, 0.0])


def test_the_interpreter_goes_on(sc):
    # After all of the above, a run still works.
    r = sc.run("joint-a1", plant="reference", duration=0.1)
    assert r.summary["name"] == "joint-a1"


def test_a_diverging_run_raises_with_the_run_so_far(sc):
    # Full torque on arm 1 with nothing holding it: the runaway detector stops it (kinetic
    # energy pumped in, before a joint reaches its limit).
    def push(m):
        return [np.array([3000.0, 3000.0, 300.0]), np.zeros(3)]

    with pytest.raises(ct.DivergedError) as e:
        sc.run("joint-a1", plant="reference", duration=3.0, controller=push)
    err = e.value
    assert "runaway: the arms' kinetic energy rose" in err.cause and 0 < err.time < 3.0
    assert err.result.summary["diverged"]["time_s"] == err.time
    t = err.result.signals["t"]
    assert t[-1] < err.time and np.all(np.isfinite(err.result.signals["q"][0]))
