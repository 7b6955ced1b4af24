"""harness.control.landing_mpc's sparse QP, built from index triplets, against the
same problem built from scipy.sparse blocks (the implementation it replaced, kept here
as the reference): every matrix entry and every vector bit for bit equal, so the
solver gets the same data and a run the same bytes, for each optional term."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from harness.control import qp
from harness.control.landing_mpc import LandingMPC, LandingMPCSettings
from harness.control.mpc import lti_matrices, transformed_state
from landing_model import GAMMA, P, TAU

DEG = math.pi / 180.0


def reference_problem(mpc: LandingMPC, params, k, A, B, e0, z0, u_prev) -> dict:
    """The QP's data as the block form builds it (the module docstring's problem)."""
    c, tau, N = mpc.cfg, mpc.tau, mpc.N
    nz = 4 * N
    wj = np.ones(N)
    wj[-1] += c.q_term
    Q4 = np.zeros((4, 4))
    w_p = None
    for w, a in mpc._stage_rows(tau, mpc._times_to_go(params, k)):
        if np.ndim(w):
            w_p = w
        else:
            Q4 += w * np.outer(a, a)
    P_z = sp.kron(sp.diags(2.0 * wj), sp.csc_matrix(Q4), format="csc")
    if w_p is not None:
        P_z = P_z + sp.diags(np.kron(2.0 * wj * w_p / DEG**2, [1.0, 0.0, 0.0, 0.0]), format="csc")
    D = sp.eye(N, format="csc") - sp.eye(N, k=-1, format="csc")
    d = np.zeros(N)
    d[0] = u_prev
    r = c.r_du / DEG**2
    P_u = 2.0 * r * (D.T @ D)
    q_u = -2.0 * r * (D.T @ d)
    if c.r_u > 0:
        ru = c.r_u / DEG**2
        P_u = P_u + 2.0 * ru * sp.eye(N)
        q_u = q_u - 2.0 * ru * e0
    Aeq_u = sp.kron(sp.eye(N), -B.reshape(4, 1), format="csc")
    Aeq_z = sp.eye(nz, format="csc") - sp.kron(sp.eye(N, k=-1), A, format="csc")
    b_eq = np.tile(-B * e0, N)
    b_eq[:4] += A @ z0
    rows_u, rows_z, rows_s, b_rows = [], [], [], []
    n_s = 0

    def soft(Gz, h_hi, h_lo):
        nonlocal n_s
        m = Gz.shape[0]
        for sign, h in ((1.0, h_hi), (-1.0, -h_lo)):
            rows_u.append(sp.csc_matrix((m, N)))
            rows_z.append(sign * Gz)
            rows_s.append((n_s, m))
            b_rows.append(np.broadcast_to(np.asarray(h, dtype=float), (m,)))
        n_s += m

    if c.fov:
        use, a1 = mpc._fov_rows(params, k)
        if use.size:
            G_fov = sp.csc_matrix((a1.ravel() / DEG, (np.repeat(np.arange(use.size), 4),
                                                      (4 * use[:, None] + np.arange(4)).ravel())),
                                  shape=(use.size, nz))
            soft(G_fov, mpc.y1_max / DEG + params.theta_0 / DEG, mpc.y1_min / DEG + params.theta_0 / DEG)
    if c.pitch_band:
        G = sp.csc_matrix((np.full(N, 1.0 / DEG), (np.arange(N), 4 * np.arange(N) + 1)), shape=(N, nz))
        soft(G, np.full(N, c.pitch_max_deg - params.theta_0 / DEG), np.full(N, c.pitch_min_deg - params.theta_0 / DEG))
    if c.theta_v_band_deg > 0:
        ap = np.array([-1.0 / tau, 0.0, 1.0 / tau, 0.0]) / DEG
        G = sp.kron(sp.eye(N), sp.csc_matrix(ap.reshape(1, 4)), format="csc")
        soft(G, np.full(N, c.theta_v_band_deg), np.full(N, -c.theta_v_band_deg))
    A_rows = []
    for (s0, m), Gu, Gz in zip(rows_s, rows_u, rows_z):
        Gs = sp.csc_matrix((-np.ones(m), (np.arange(m), s0 + np.arange(m))), shape=(m, n_s))
        A_rows.append(sp.hstack([Gu, Gz, Gs], format="csc"))
    if c.du_max_deg > 0:
        dm = c.du_max_deg * DEG
        Dm = sp.hstack([D, sp.csc_matrix((N, nz + n_s))], format="csc")
        A_rows += [Dm, -Dm]
        b_rows += [dm + d, dm - d]
    lim = np.full(N, mpc.limit_rad)
    return dict(P=sp.block_diag([P_u, P_z, sp.csc_matrix((n_s, n_s))], format="csc"),
                q=np.concatenate([q_u, np.zeros(nz), np.full(n_s, c.fov_penalty)]),
                A_eq=sp.hstack([Aeq_u, Aeq_z, sp.csc_matrix((nz, n_s))], format="csc"), b_eq=b_eq,
                A_in=sp.vstack(A_rows, format="csc") if A_rows else None,
                b_in=np.concatenate(b_rows) if b_rows else None,
                lb=np.concatenate([-lim, np.full(nz, -np.inf), np.zeros(n_s)]),
                ub=np.concatenate([lim, np.full(nz, np.inf), np.full(n_s, np.inf)]),
                scale=np.concatenate([lim, np.full(nz, DEG), np.ones(n_s)]))


CASES = {
    "defaults": {},
    "input offset and terminal weights": dict(r_u=5.0, q_term=3.0),
    "rate limit": dict(du_max_deg=0.05),
    "time-to-go scheduled P row": dict(p_time_tgo_frac=0.4, p_time_s=1.2),
    "no soft rows": dict(fov=False, pitch_band=False, theta_v_band_deg=0.0),
    "field of view only": dict(pitch_band=False, theta_v_band_deg=0.0, horizon=37),
    "pitch band only": dict(fov=False, theta_v_band_deg=0.0),
    "flight-path band only": dict(fov=False, pitch_band=False),
    "shortest plan, every option": dict(horizon=5, r_u=5.0, q_term=3.0, du_max_deg=0.05, p_time_tgo_frac=0.4),
}


@pytest.mark.parametrize("k", [0, 150, 380, 402])      # t_f 8.1 s: FOV rows over all, part, none of the plan
@pytest.mark.parametrize("case", list(CASES))
def test_triplet_build_is_bit_for_bit_the_block_build(case, k, monkeypatch):
    rng = np.random.default_rng(len(case) + k)
    mpc = LandingMPC(LandingMPCSettings(**CASES[case]), TAU, 12.0, 24.0, GAMMA)
    A, B, e0 = lti_matrices(P, TAU)
    x0 = transformed_state(P, TAU, k, rng.normal(0, 0.01, 2), P.theta_0 + rng.normal(0, 0.01, 2))
    u_prev = float(rng.normal(0, 0.05))
    z0 = A @ x0 + B * (u_prev - e0)
    got = {}
    solve = qp.solve_qp

    def capture(Pm, q, **kw):
        got.update(P=Pm, q=q, **kw)
        return solve(Pm, q, **kw)

    monkeypatch.setattr(qp, "solve_qp", capture)
    res, _ = mpc._solve_sparse(P, k, A, B, e0, z0, u_prev)
    assert res.ok
    want = reference_problem(mpc, P, k, A, B, e0, z0, u_prev)
    for name in ("P", "A_eq", "A_in"):
        if want[name] is None:
            assert got[name] is None, name
            continue
        assert got[name].shape == want[name].shape, name
        for g, w in zip(qp._triplets(got[name]), qp._triplets(want[name])):
            assert g.dtype == w.dtype and np.array_equal(g.view(np.uint8), w.view(np.uint8)), name
    for name in ("q", "b_eq", "b_in", "lb", "ub", "scale"):
        if want[name] is None:
            assert got[name] is None, name
            continue
        g, w = np.asarray(got[name], dtype=float), np.asarray(want[name], dtype=float)
        assert g.shape == w.shape and np.array_equal(g.view(np.uint8), w.view(np.uint8)), name
