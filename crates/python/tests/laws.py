"""The thesis' joint-space regulators written in Python against the package's API, to check
that a Python law run through ``Scenario.run(controller=...)`` is exactly the Rust one.

(4.5):  tau_i = J_i^T x_i - K_d qd_i + g^_i,   x = (W†W + alpha V V†) y + W† g^_e,
        y_i = J_i^-T K_p (q_d,i - q_i),        q_d = IK(reference)
(4.26): x += V (h_int,d + K_f (h_int,d - h_int)),  h_int = V† h  (here h_int,d = 0)

with the controller's model of the cell (``Scenario.planar_cell``: its gravity estimates
g^, g^_e) and the variant's gains (``Scenario.gains``).
"""

import numpy as np


def per_arm(gains):
    """Each arm's diagonal gain matrix from a resolved gain: one list for both arms, or one list
    per arm (a cell of two different arms)."""
    g = np.asarray(gains, dtype=float)
    return [np.diag(g)] * 2 if g.ndim == 1 else [np.diag(row) for row in g]


class JointSpaceFiltering:
    """Kinetostatic filtering in joint space, eq. (4.5), with the internal-force loop of
    (4.26) when ``k_f > 0``."""

    def __init__(self, cell, gains):
        self.cell = cell
        self.kp = per_arm(gains["k_p"])
        self.kd = per_arm(gains["k_d"])
        self.alpha = gains["alpha"]
        self.kf = gains["k_f"]
        self.calls = 0

    def reset(self):
        self.calls = 0

    def __call__(self, m):
        self.calls += 1
        k = self.cell.kinematics(m.q)
        q_d = self.cell.inverse_kinematics(m.reference)
        jac = k.jacobian
        y = [np.linalg.solve(jac[i].T, self.kp[i] @ (q_d[i] - m.q[i])) for i in range(2)]
        x = k.grasp.filter(self.alpha, y) + k.grasp.share_external(self.cell.object_gravity)
        if self.kf > 0.0:
            h = self.cell.planar_wrenches(k, m.wrench)
            h_int = k.grasp.internal(h)
            x = x + k.grasp.spread_internal(-self.kf * h_int)
        return [jac[i].T @ x[i] - self.kd[i] @ m.qd[i] + k.gravity[i] for i in range(2)]
