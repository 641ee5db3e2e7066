"""Runs from Python are the CLI's runs: the same `summary.json` entry (wall-clock fields aside),
the same MCAP bytes, the same numbers from threads as serially; sweeps give the CLI's table."""

import concurrent.futures as cf
import csv
import json

import numpy as np
import pytest

import coop_testbed as ct

WALL = {"wall_time_s", "real_time_factor"}


def without_wall(entry):
    return {k: v for k, v in entry.items() if k not in WALL}


@pytest.mark.parametrize("plant", ["reference", "rapier"])
@pytest.mark.parametrize(
    "scenario,variant",
    [("compress-5mm", "joint-a05-loop"), ("compress-5mm", "operational-a1-rigid"),
     ("compress-5mm", "master-slave"), ("clik-singular", None),
     ("spatial-squeeze", "joint-a05-loop"), ("panda-whole-squeeze", "operational-a05-loop")],
)
def test_summary_and_log_equal_the_cli(cli, tmp_path, scenario, variant, plant):
    sc = ct.Scenario.load(scenario)
    variant = variant or sc.variants[0]
    cli(scenario, "--variant", variant, "--plant", plant, "--duration", 0.6, "--out", tmp_path / "cli")
    want = json.loads((tmp_path / "cli" / scenario / "summary.json").read_text())["variants"]
    assert len(want) == 1
    r = sc.run(variant, plant=plant, duration=0.6, logs=tmp_path / "py")
    assert without_wall(r.summary) == without_wall(want[0])
    assert r.summary["wall_time_s"] > 0
    log = tmp_path / "py" / scenario / f"{variant}.mcap"
    assert r.log == str(log)
    assert log.read_bytes() == (tmp_path / "cli" / scenario / f"{variant}.mcap").read_bytes()
    # The signals are the run's: one row per control tick, the last state the summary's.
    s = r.signals
    assert s["t"].shape == (300,) and s["q"][0].shape[0] == 300
    np.testing.assert_allclose(np.diff(s["t"]), ct.CONTROL_PERIOD, rtol=0, atol=1e-12)
    if "steady_state" in r.summary and r.summary.get("kinematic") is None:
        window = s["t"] >= 0.6 - 0.5 - 1e-9
        mean = s["h_int_planar"][window].mean(axis=0)
        np.testing.assert_allclose(mean, r.summary["steady_state"]["internal_force_planar"],
                                   rtol=1e-12, atol=1e-9)


def test_a_spatial_variant_predicts_what_its_summary_holds():
    # arms = "whole": the 6-D predictor answers `predict`, as the run's `predicted`.
    sc = ct.Scenario.load("spatial-squeeze")
    r = sc.run("operational-a1-rigid", plant="reference", duration=0.4)
    p = sc.predict("operational-a1-rigid")
    assert p["internal_force_world"] == r.summary["predicted"]["internal_force_world"]
    assert r.summary["spatial"]["predictor_residual"] < 1e-9


def test_seven_joint_whole_arms_run_and_predict_from_python():
    # Two whole Pandas: seven joints per arm in the signals, the 6-D predictor of 14 joints.
    sc = ct.Scenario.load("panda-whole-squeeze")
    r = sc.run("joint-a1", plant="reference", duration=0.4)
    assert [np.asarray(q).shape[1] for q in r.signals["q"]] == [7, 7]
    assert len(r.summary["spatial"]["predicted_q"]) == 14
    p = sc.predict("joint-a1")
    assert p["internal_force_world"] == r.summary["predicted"]["internal_force_world"]


def test_threads_give_the_serial_numbers():
    sc = ct.Scenario.load("compress-5mm")
    variants = ["joint-a1", "joint-a05-loop", "operational-a1", "operational-a05-loop-rigid"]

    def run(v):
        return sc.run(v, plant="rapier", duration=0.5)

    serial = [run(v) for v in variants]
    with cf.ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(run, variants))
    for a, b in zip(serial, threaded):
        assert without_wall(a.summary) == without_wall(b.summary)
        for key, value in a.signals.items():
            for x, y in zip(value if isinstance(value, tuple) else [value],
                            b.signals[key] if isinstance(value, tuple) else [b.signals[key]]):
                np.testing.assert_array_equal(x, y)


def test_sweep_equals_the_cli(cli, root, tmp_path):
    sweep = tmp_path / "tiny.toml"
    sweep.write_text(f'''name = "tiny"
description = "two values of alpha on the reference plant, 0.6 s"
scenario = "{root / 'scenarios' / 'compress-5mm.toml'}"
variants = ["joint-a1"]

[[axes]]
key = "controller.alpha"
values = [0.5, 1.0]

[[axes]]
key = "duration"
values = [0.6]

[[axes]]
key = "plant.kind"
values = ["reference"]
''')
    table = ct.sweep(str(sweep), jobs=2, out=tmp_path / "py")
    cli("sweep", sweep, "--jobs", 1, "--out", tmp_path / "cli")
    with open(tmp_path / "cli" / "tiny" / "table.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and set(table) == set(rows[0])
    for key, column in table.items():
        want = [r[key] for r in rows]
        if isinstance(column, np.ndarray):
            np.testing.assert_array_equal(column, np.array(want, dtype=float))
        else:
            assert column == want
    assert (tmp_path / "py" / "tiny" / "table.csv").read_bytes() == \
        (tmp_path / "cli" / "tiny" / "table.csv").read_bytes()


def test_set_takes_non_finite_floats_as_toml():
    sc = ct.Scenario.load("compress-5mm")
    off = sc.set({"plant.runaway.energy_growth": float("inf")}, variants=["joint-a1"])
    assert "plant.runaway.energy_growth=inf" in off.overrides
    with pytest.raises(ct.InputError, match="NaN is outside"):
        sc.set({"controller.alpha": float("nan")}, variants=["joint-a1"])


def test_three_arms_run_from_python_as_from_the_cli(cli, tmp_path):
    # A cell of three arms (no plane): the summary the CLI writes, the 12 internal components
    # per tick (arm 2's excess, then arm 3's), their window mean the summary's, no planar signals.
    sc = ct.Scenario.load("three-arm-squeeze")
    cli("three-arm-squeeze", "--variant", "joint-a05-loop", "--plant", "reference",
        "--duration", 0.6, "--no-logs", "--out", tmp_path / "cli")
    want = json.loads((tmp_path / "cli" / "three-arm-squeeze" / "summary.json").read_text())
    r = sc.run("joint-a05-loop", plant="reference", duration=0.6)
    assert without_wall(r.summary) == without_wall(want["variants"][0])
    s = r.signals
    assert s["h_int_world"].shape == (300, 12)
    assert s["task_error"].shape == (300, 18)
    assert len(s["q"]) == 3 and "h_int_planar" not in s and "reference" not in s
    window = s["t"] >= 0.6 - 0.5 - 1e-9
    np.testing.assert_allclose(s["h_int_world"][window].mean(axis=0),
                               r.summary["steady_state"]["internal_force_world"],
                               rtol=1e-12, atol=1e-9)
    p = sc.predict("joint-a05-loop")
    assert p["internal_force_world"] == r.summary["predicted"]["internal_force_world"]
