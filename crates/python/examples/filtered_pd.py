"""A filtered PD law in Python — the thesis' joint-space kinetostatic filtering (4.5) — run on
the compress-5mm squeeze beside the Rust law, and its internal force plotted.

    python crates/python/examples/filtered_pd.py [--alpha 0.5] [--plant rapier] [--out PNG]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import coop_testbed as ct


class FilteredPD:
    """tau_i = J_i^T x_i - K_d qd_i + g^_i,  x = (W†W + alpha V V†) J^-T K_p (q_d - q) + W† g^_e."""

    def __init__(self, cell, kp, kd, alpha):
        self.cell, self.kp, self.kd, self.alpha = cell, np.diag(kp), np.diag(kd), alpha

    def __call__(self, m):
        k = self.cell.kinematics(m.q)
        q_d = self.cell.inverse_kinematics(m.reference)  # on-line IK of the task's reference
        y = [np.linalg.solve(k.jacobian[i].T, self.kp @ (q_d[i] - m.q[i])) for i in range(2)]
        x = k.grasp.filter(self.alpha, y) + k.grasp.share_external(self.cell.object_gravity)
        return [k.jacobian[i].T @ x[i] - self.kd @ m.qd[i] + k.gravity[i] for i in range(2)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha", type=float, default=0.5)
    ap.add_argument("--plant", default="rapier", choices=["rapier", "reference"])
    ap.add_argument("--out", default="out/python-filtered-pd.png")
    a = ap.parse_args()

    variant = "joint-a1"  # (4.1); with controller.alpha set it is (4.5)
    sc = ct.Scenario.load("compress-5mm").set({"controller.alpha": a.alpha}, variants=[variant])
    g = sc.gains(variant)
    law = FilteredPD(sc.planar_cell(variant), g["k_p"], g["k_d"], g["alpha"])
    py = sc.run(variant, plant=a.plant, controller=law)
    rust = sc.run(variant, plant=a.plant)

    s, p = py.summary["steady_state"], py.summary["predicted"]
    print(f"alpha = {a.alpha}, {a.plant} plant: steady f_int,x = {s['internal_force_planar'][0]:.3f} N "
          f"(predictor {p['internal_force_planar'][0]:.3f} N); Python law "
          f"{py.summary['wall_time_s']:.2f} s wall, Rust law {rust.summary['wall_time_s']:.2f} s; "
          f"max |q_py - q_rust| = {max(np.abs(py.signals['q'][i] - rust.signals['q'][i]).max() for i in range(2)):.1e} rad")

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(rust.signals["t"], rust.signals["h_int_planar"][:, 0], lw=3, alpha=0.4, label="Rust law (4.5)")
    ax.plot(py.signals["t"], py.signals["h_int_planar"][:, 0], lw=1, label="Python law")
    ax.axhline(p["internal_force_planar"][0], ls="--", c="k", lw=0.8, label="predictor")
    ax.set(xlabel="t (s)", ylabel="f_int,x (N), compression < 0",
           title=f"compress-5mm, joint-space filtering α = {a.alpha} ({a.plant})")
    ax.legend()
    fig.tight_layout()
    import pathlib

    pathlib.Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
