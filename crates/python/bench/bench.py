"""Costs of the Python package, measured on this machine (docs/guide/python.md):

1. cost per control tick of a whole run, the Rust law beside the Python re-implementation of
   the same law (tests/laws.py: (4.26) with (4.5), α = 0.5), on both plants; the Python law's
   call alone on one recorded measurement;
2. a whole compress-5mm variant (4 s simulated) with the Python law: its real-time factor;
3. the twelve joint/operational variants from 2 Python threads against serially (Rust laws: the
   GIL is released), and four runs with the Python law (which takes the GIL every tick).

Rounds are interleaved; min / median / max are printed.

    python crates/python/bench/bench.py [--rounds 5]
"""

import argparse
import concurrent.futures as cf
import multiprocessing
import os
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import coop_testbed as ct  # noqa: E402
from laws import JointSpaceFiltering  # noqa: E402

VARIANT = "joint-a05-loop"
# The twelve joint- and operational-space variants (compliant and rigid object).
PARALLEL = [f"{law}-{v}{obj}" for obj in ["", "-rigid"] for law in ["joint", "operational"]
            for v in ["a1", "a1-loop", "a05-loop"]]


def python_law_run(_):
    """One Python-law run in a worker process (module level, so that a process pool can call
    it): each process has its own interpreter and GIL."""
    sc = ct.Scenario.load("compress-5mm")
    law = JointSpaceFiltering(sc.planar_cell(VARIANT), sc.gains(VARIANT))
    return sc.run(VARIANT, plant="rapier", controller=law).summary["steady_state"]


def fmt(xs, unit, scale=1.0):
    xs = sorted(x * scale for x in xs)
    return f"{xs[0]:.2f} / {statistics.median(xs):.2f} / {xs[-1]:.2f} {unit}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"machine: {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"coop_testbed {ct.__version__}; load {os.getloadavg()[0]:.2f}")
    sc = ct.Scenario.load("compress-5mm")
    law = JointSpaceFiltering(sc.planar_cell(VARIANT), sc.gains(VARIANT))
    ticks = len(sc.run(VARIANT, plant="reference").signals["t"])

    # One recorded measurement, to time the law's call alone.
    seen = []
    sc.run(VARIANT, plant="reference", duration=0.01, controller=lambda m: seen.append(m) or law(m))
    m = seen[-1]

    runs = {(p, k): [] for p in ["reference", "rapier"] for k in ["rust", "python"]}
    call, serial, threaded, py_serial, py_threaded, py_procs = [], [], [], [], [], []
    procs = cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn"))
    list(procs.map(python_law_run, range(2)))  # start the workers outside the timing
    for _ in range(a.rounds):
        for plant in ["reference", "rapier"]:
            for kind in ["rust", "python"]:
                t = time.perf_counter()
                sc.run(VARIANT, plant=plant, controller=law if kind == "python" else None)
                runs[plant, kind].append(time.perf_counter() - t)
        t = time.perf_counter()
        for _ in range(1000):
            law(m)
        call.append((time.perf_counter() - t) / 1000)
        t = time.perf_counter()
        for v in PARALLEL:
            sc.run(v, plant="rapier")
        serial.append(time.perf_counter() - t)
        t = time.perf_counter()
        with cf.ThreadPoolExecutor(2) as pool:
            list(pool.map(lambda v: sc.run(v, plant="rapier"), PARALLEL))
        threaded.append(time.perf_counter() - t)
        py_law = lambda _: sc.run(VARIANT, plant="rapier",
                                  controller=JointSpaceFiltering(sc.planar_cell(VARIANT), sc.gains(VARIANT)))
        t = time.perf_counter()
        for k in range(4):
            py_law(k)
        py_serial.append(time.perf_counter() - t)
        t = time.perf_counter()
        with cf.ThreadPoolExecutor(2) as pool:
            list(pool.map(py_law, range(4)))
        py_threaded.append(time.perf_counter() - t)
        t = time.perf_counter()
        list(procs.map(python_law_run, range(4)))
        py_procs.append(time.perf_counter() - t)

    print(f"\n{VARIANT}, {ticks} ticks (4 s simulated), whole run per control tick (min / median / max):")
    for plant in ["reference", "rapier"]:
        rust, py = runs[plant, "rust"], runs[plant, "python"]
        print(f"  {plant:<9} Rust law {fmt(rust, 'µs', 1e6 / ticks)}   Python law {fmt(py, 'µs', 1e6 / ticks)}"
              f"   real-time factor with the Python law {4.0 / statistics.median(py):.1f}×")
    print(f"  the Python law's call alone: {fmt(call, 'µs', 1e6)}")
    ratio = [t / s for t, s in zip(threaded, serial)]
    print(f"\n{len(PARALLEL)} compress-5mm variants on Rapier (Rust laws): serial {fmt(serial, 's')}, "
          f"2 threads {fmt(threaded, 's')}; threads / serial {fmt(ratio, '')}")
    ratio = [t / s for t, s in zip(py_threaded, py_serial)]
    print(f"4 runs of {VARIANT} with the Python law on Rapier: serial {fmt(py_serial, 's')}, "
          f"2 threads {fmt(py_threaded, 's')}; threads / serial {fmt(ratio, '')}")
    ratio = [t / s for t, s in zip(py_procs, py_serial)]
    print(f"  the same from 2 processes (ProcessPoolExecutor): {fmt(py_procs, 's')}; processes / serial {fmt(ratio, '')}")
    procs.shutdown()


if __name__ == "__main__":  # the spawned workers import this file without running main
    main()
