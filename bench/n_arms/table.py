#!/usr/bin/env python3
"""The table of issue 28 (cost against the number of arms) from criterion's saved baselines.

Usage: python3 bench/n_arms/table.py [target/criterion] r1 r2 ...
after `cargo bench -p sim -p control --bench n_arms -- ... --save-baseline rN` for each round.
Prints, per case and K = 2, 3, 4, in µs: the lowest of the rounds' medians ("best") and the
median of the rounds' medians, and their ratios to K = 2's. On the 2-core VMs of this project the
speed of a run changes abruptly by up to ~1.7× for tens of seconds (a bench's samples fall in two
levels), so a round's median can sit on the slow level; the best round is the stable figure.
"""
import json
import os
import statistics
import sys

args = sys.argv[1:]
root = "target/criterion"
if args and os.path.isdir(args[0]):
    root, args = args[0], args[1:]
rounds = args or ["new"]

CASES = [
    ("reference plant, compliant", "n_arms/reference_compliant_k{}"),
    ("reference plant, rigid", "n_arms/reference_rigid_k{}"),
    ("Rapier, 1 substep, compliant", "n_arms/rapier_substeps1_compliant_k{}"),
    ("Rapier, 1 substep, rigid", "n_arms/rapier_substeps1_rigid_k{}"),
    ("Rapier, 4 substeps, compliant", "n_arms/rapier_substeps4_compliant_k{}"),
    ("Rapier, 4 substeps, rigid", "n_arms/rapier_substeps4_rigid_k{}"),
    ("tick, joint space α = 0.5 + loop", "n_arms_tick_joint_a05_loop_k{}"),
    ("tick, operational space α = 0.5 + loop", "n_arms_tick_operational_a05_loop_k{}"),
]


def median_us(path, baseline):
    with open(os.path.join(root, path, baseline, "estimates.json")) as f:
        return json.load(f)["median"]["point_estimate"] / 1000.0


print(f"rounds: {', '.join(rounds)}; µs per step / tick, best round's median / median of the rounds' medians")
print("| case | K = 2 | K = 3 | K = 4 | K = 3 ÷ K = 2 | K = 4 ÷ K = 2 |")
print("|---|---|---|---|---|---|")
for name, path in CASES:
    best, mid = [], []
    for k in (2, 3, 4):
        per_round = [median_us(path.format(k), r) for r in rounds]
        best.append(min(per_round))
        mid.append(statistics.median(per_round))
    cells = [f"{b:.1f} / {m:.1f}" for b, m in zip(best, mid)]
    ratios = [f"{best[i] / best[0]:.2f} / {mid[i] / mid[0]:.2f}" for i in (1, 2)]
    print(f"| {name} | {' | '.join(cells)} | {' | '.join(ratios)} |")
