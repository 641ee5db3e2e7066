"""`Grasp` (spatial and planar) and the filter satisfy the identities of ch. 2 (digest §3): W W† = I,
V† V = I, W V = O, V† W† = O, W†W + V V† = I; the filter (W†W + α V V†) keeps the external
part and scales the internal one by α; compression is negative."""

import numpy as np
import pytest

import coop_testbed as ct

RNG = np.random.default_rng(11)
TOL = 1e-12


def grasps():
    for _ in range(5):
        yield ct.Grasp(RNG.normal(size=3), RNG.normal(size=3))
    p1, p2 = np.array([0.1, -0.4, 1.0]), np.array([0.1, 0.3, 1.2])
    yield ct.Grasp.from_positions(p1, p2)


def planar_grasps():
    for _ in range(5):
        yield ct.Grasp(RNG.normal(size=2), RNG.normal(size=2))


@pytest.mark.parametrize("make", [grasps, planar_grasps])
def test_grasp_identities(make):
    for g in make():
        W, Wp, V, Vp = g.W, g.W_pinv, g.V, g.V_pinv
        m = W.shape[0]
        assert W.shape == (m, 2 * m) and Wp.shape == (2 * m, m)
        assert V.shape == (2 * m, m) and Vp.shape == (m, 2 * m)
        np.testing.assert_allclose(W @ Wp, np.eye(m), atol=TOL)
        np.testing.assert_allclose(Vp @ V, np.eye(m), atol=TOL)
        np.testing.assert_allclose(W @ V, 0, atol=TOL)
        np.testing.assert_allclose(Vp @ Wp, 0, atol=TOL)
        np.testing.assert_allclose(Wp @ W + V @ Vp, np.eye(2 * m), atol=TOL)
        # W† is the Moore–Penrose pseudo-inverse only at the sticks; it is always a right inverse.
        h = RNG.normal(size=2 * m)
        np.testing.assert_allclose(g.external(h), W @ h, atol=TOL)
        np.testing.assert_allclose(g.internal(h), Vp @ h, atol=TOL)
        for alpha in [0.0, 0.25, 0.5, 1.0]:
            f = g.filter(alpha, h)
            np.testing.assert_allclose(f, (Wp @ W + alpha * V @ Vp) @ h, atol=TOL)
            np.testing.assert_allclose(W @ f, W @ h, atol=TOL)
            np.testing.assert_allclose(Vp @ f, alpha * (Vp @ h), atol=TOL)
        np.testing.assert_allclose(g.filter(1.0, h), h, atol=TOL)
        f0 = g.filter(0.0, h)
        np.testing.assert_allclose(g.filter(0.0, f0), f0, atol=TOL)  # a projector
        # Two rows in, two rows out.
        assert g.filter(0.5, h.reshape(2, m)).shape == (2, m)
        np.testing.assert_allclose(g.filter(0.5, h.reshape(2, m)).ravel(), g.filter(0.5, h), atol=TOL)


def test_squeeze_is_negative():
    # End effectors on the y axis of the world, 2 on the +y side, pushing towards each other.
    g = ct.Grasp.from_positions([0, -0.1, 1], [0, 0.1, 1])
    h = np.array([0, 10, 0, 0, 0, 0, 0, -10, 0, 0, 0, 0], float)
    np.testing.assert_allclose(g.internal(h), [0, -10, 0, 0, 0, 0], atol=TOL)
    np.testing.assert_allclose(g.external(h), 0, atol=TOL)


def test_planar_is_the_restriction_of_spatial():
    r1, r2 = RNG.normal(size=2), RNG.normal(size=2)
    p = ct.Grasp(r1, r2)
    # Planar frame x, y → world y, z (normal +x_W): [f_x, f_y, μ_z] ↔ [f_y, f_z, μ_x] in W.
    s = ct.Grasp([0, r1[0], r1[1]], [0, r2[0], r2[1]])
    rows = [1, 2, 3]
    cols = rows + [6 + k for k in rows]
    np.testing.assert_allclose(p.W, s.W[np.ix_(rows, cols)], atol=TOL)
    np.testing.assert_allclose(p.V_pinv, s.V_pinv[np.ix_(rows, cols)], atol=TOL)


def test_cooperative_variables():
    def pose(rotvec, p):
        th = np.linalg.norm(rotvec)
        k = rotvec / th
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        h = np.eye(4)
        h[:3, :3] = np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K
        h[:3, 3] = p
        return h

    x1 = pose(np.array([0.3, -0.2, 0.5]), [0.2, -0.3, 1.0])
    x2 = pose(np.array([-0.1, 0.4, 0.2]), [0.1, 0.4, 1.1])
    c = ct.cooperative_variables(x1, x2)
    np.testing.assert_allclose(c["p_a"], (x1[:3, 3] + x2[:3, 3]) / 2, atol=TOL)
    np.testing.assert_allclose(c["p_r"], x2[:3, 3] - x1[:3, 3], atol=TOL)
    np.testing.assert_allclose(c["R_r1"], x1[:3, :3].T @ x2[:3, :3], atol=TOL)
    np.testing.assert_allclose(c["p_r1"], x1[:3, :3].T @ (x2[:3, 3] - x1[:3, 3]), atol=TOL)
    # R_a is R_1 rotated by half the relative rotation (2.27): R_a = R_1 Rot(r, ϑ/2).
    r_half = x1[:3, :3].T @ c["R_a"]
    np.testing.assert_allclose(r_half @ r_half, c["R_r1"], atol=TOL)
