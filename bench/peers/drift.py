#!/usr/bin/env python3
"""How long the held rest lasts: the bench's cases in MuJoCo, run continuously from rest at q0.

The bench holds static torques (gravity + squeeze) open loop. Without friction that rest is an
unstable equilibrium; this prints, per case and for the primary MuJoCo model of peers.py,
the growth rates of its unstable modes (eigenvalues of the one-step transition, finite
differences, `mjd_transitionFD`) and the largest |q − q0| after 1, 2, 5, 10 and 20 s, without
friction (the benchmark's model) and with our plants' friction law near rest as joint damping
(`F_v + F_c/q̇_s`, eq. (6.4) below its threshold, read from the URDFs). Run through
`bench/peers/run.sh drift`.
"""

from __future__ import annotations

import argparse
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import mujoco

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peers  # noqa: E402

TESTBED_NS = "{https://github.com/cooperative-testbed/urdf}"
MARKS = [1, 2, 5, 10, 20]


def friction_slopes(urdf: str) -> dict[str, float]:
    """`F_v + F_c/q̇_s` per joint: the slope of eq. (6.4) below its velocity threshold."""
    root = ET.parse(peers.ROOT / urdf).getroot()
    fv, fc, qs = {}, {}, {}
    for j in root.findall("joint"):
        dyn = j.find("dynamics")
        if dyn is not None:
            fv[j.get("name")] = float(dyn.get("damping", 0))
            fc[j.get("name")] = float(dyn.get("friction", 0))
    for tr in root.findall("transmission"):
        j = tr.find("joint")
        th = j.find(f"{TESTBED_NS}coulomb_velocity_threshold")
        if th is not None:
            qs[j.get("name")] = float(th.get("value"))
    return {n: fv[n] + (fc[n] / qs[n] if n in qs else 0.0) for n in fv}


def set_damping(cell: peers.Cell, on: bool) -> None:
    m = cell.m
    for a in cell.setup["arms"]:
        slope = friction_slopes(a["urdf"])
        for jn in a["free_joints"]:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{a['name']}/{jn}")
            m.dof_damping[m.jnt_dofadr[jid]] = slope[jn] if on else 0.0


def growth_rates(cell: peers.Cell) -> np.ndarray:
    m = cell.m
    d = cell.data()
    n = 2 * m.nv + m.na
    A = np.zeros((n, n))
    mujoco.mjd_transitionFD(m, d, 1e-7, 1, A, None, None, None)
    lam = np.log(np.abs(np.linalg.eigvals(A))) / m.opt.timestep
    return np.sort(lam[lam > 1e-3])[::-1]


def excursions(cell: peers.Cell) -> list[float]:
    m = cell.m
    d = cell.data()
    q0 = cell.q0()
    out, t = [], 0
    for mark in MARKS:
        n = int(round((mark - t) / m.opt.timestep))
        mujoco.mj_step(m, d, nstep=n)
        t = mark
        out.append(float(np.max(np.abs(d.qpos - q0))))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default=str(peers.ROOT / "target/release/run-scenario"))
    ap.add_argument("--plugin", default=str(peers.ROOT / "target/peers/libtestbed_spring.so"))
    args = ap.parse_args()
    args.bin, args.plugin = str(Path(args.bin).resolve()), str(Path(args.plugin).resolve())
    # MuJoCo logs its warnings (the runs that blow up) to MUJOCO_LOG.TXT in the cwd
    out = peers.ROOT / "target/peers"
    out.mkdir(parents=True, exist_ok=True)
    os.chdir(out)
    plugin_ok = Path(args.plugin).is_file()
    if plugin_ok:
        mujoco.mj_loadPluginLibrary(args.plugin)
    setups = {s["case"]: s for s in peers.run_ours(Path(args.bin), 100, peers.CASES)["setups"]}
    print(
        "| case | MuJoCo model | joint damping | unstable growth rates 1/s "
        + "".join(f"| max \\|q − q0\\| at {t} s " for t in MARKS)
        + "|"
    )
    print("|---|---|---|---" + "|---" * len(MARKS) + "|")
    for case in peers.CASES:
        built, _ = peers.build_case(setups[case], plugin_ok)
        settings = [s for s in built["settings"] if s[4]]
        settings += [
            s for s in built["settings"] if s[0] == "weld default" and s[3] == settings[0][3]
        ]
        for s in settings:
            cell = built["models"][s[1]]
            peers.configure(cell, s)
            for on in (False, True):
                set_damping(cell, on)
                lam = growth_rates(cell)
                ex = excursions(cell)
                rates = ", ".join(f"{x:.2f}" for x in lam) or "none"
                print(
                    f"| {case} | {s[0]}, {peers.integrator_name(s[3])} "
                    f"| {'F_v + F_c/q̇_s' if on else 'none'} | {rates} "
                    + "".join(f"| {x:.1e} " for x in ex)
                    + "|"
                )
            set_damping(cell, False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
