"""Move blocking and thinned soft rows in the landing MPC (a cheaper QP).

``move_block_frames`` holds the plan's input over blocks of frames, ``soft_row_frames`` puts
the soft rows on every S-th plan frame only. The sparse and the condensed problems implement
both independently (the sparse one maps each frame's model row to its block's input, the
condensed one sums the input's responses over each block), so their plans are compared at
tight solver tolerances; the blocked plan is also checked against the unblocked QP with the
blocks imposed as equality rows, a third build.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.config import ModelParams
from harness.control import qp
from harness.control.landing_mpc import LandingMPC, LandingMPCSettings, move_blocks
from harness.control.mpc import transformed_state
from harness.estimation import model as M

DEG = math.pi / 180.0
TAU = 0.02
GAMMA = -math.atan(1 / 9)
P = ModelParams(t_f=8.1, C_v_to_v=1.47, C_v_to_q=15.4, C_theta_to_v=1.82, theta_0=0.033,
                C_theta_to_q=-18.0, C_q_to_q=-3.5, C_de_to_q=-9.5, delta_0=0.027, C_w=720.0)
TIGHT = qp.default_settings(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, max_iter=400)
# below the slope and pitched up: some flight-path band rows are active (24 slacks)
PATH_ROWS = (100, (2.0 * DEG, 2.0 * DEG), (P.theta_0 + 3 * DEG, P.theta_0 + 3 * DEG), P.delta_0)
# later and pitching up: the plan reaches the elevator limit, 182 soft rows active
MANY_ROWS = (200, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.2 * DEG), 0.03)


def test_move_blocks_free_frames_then_equal_blocks():
    block, length = move_blocks(23, 5, 3)
    assert block.tolist() == [0, 1, 2] + [3] * 5 + [4] * 5 + [5] * 5 + [6] * 5
    assert length.tolist() == [1, 1, 1, 5, 5, 5, 5]
    block, length = move_blocks(10, 4, 2)                    # the last block shorter
    assert block.tolist() == [0, 1, 2, 2, 2, 2, 3, 3, 3, 3]
    block, length = move_blocks(7, 1, 3)
    assert block.tolist() == list(range(7)) and length.tolist() == [1.0] * 7


@pytest.mark.parametrize("L", [1, 4, 10])
def test_blocked_prediction_matches_stepping_the_model(L):
    """The condensed input map with blocks against the LTV model stepped with the expanded inputs."""
    mpc = LandingMPC(LandingMPCSettings(horizon=60, move_block_frames=L, move_free_frames=3), TAU, 12.0, 24.0, GAMMA)
    k, u_prev = 150, 0.02
    x = np.array([-0.01, 0.004, 0.03, 0.02])
    V = 0.03 + 0.01 * np.sin(np.arange(mpc.nu) / 2.0)
    U = V[mpc.block_of]
    xs = [x, M.step_state(x, u_prev, P, k - 1, TAU)]
    for i in range(60):
        xs.append(M.step_state(xs[-1], U[i], P, k + i, TAU))
    xs = np.array(xs)
    f, S, e0 = mpc.predictions(P, transformed_state(P, TAU, k, xs[:2, 0], xs[:2, 2]), u_prev)
    assert S.shape == (61, 4, mpc.nu)
    z = f + np.einsum("jcn,n->jc", S, V - e0)
    for j in range(0, 60, 3):
        m = k + 1 + j
        assert abs(z[j, 0] / (P.t_f - (m - 1) * TAU) - xs[j + 2, 0]) < 1e-10
        assert abs(z[j, 1] + P.theta_0 - xs[j + 2, 2]) < 1e-10


CASES = {
    "blocks": dict(move_block_frames=10),
    "blocks, 2 free frames": dict(move_block_frames=7, move_free_frames=2),
    "thinned soft rows": dict(soft_row_frames=5),
    "both": dict(move_block_frames=10, soft_row_frames=5),
    "both, every option": dict(move_block_frames=6, soft_row_frames=4, r_u=5.0, q_term=3.0, du_max_deg=0.3),
    "both, an active pitch band": dict(move_block_frames=5, soft_row_frames=4, pitch_min_deg=2.5, pitch_max_deg=3.0),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("state", [PATH_ROWS, MANY_ROWS], ids=["path-rows", "many-rows"])
def test_sparse_and_condensed_agree_with_blocks_and_thinned_rows(case, state):
    plans = []
    for form in ("sparse", "condensed"):
        mpc = LandingMPC(LandingMPCSettings(formulation=form, **CASES[case]), TAU, 12.0, 24.0, GAMMA, settings=TIGHT)
        r = mpc.step(*state[:1], P, *state[1:])
        assert r.ok, (form, r.status)
        plans.append(r)
    sparse, condensed = plans
    assert np.abs(sparse.planned_u_rad - condensed.planned_u_rad).max() < 1e-4 * DEG
    assert sparse.terminal_violation == pytest.approx(condensed.terminal_violation, abs=1e-5)


def test_the_blocked_plan_is_held_over_each_block():
    mpc = LandingMPC(LandingMPCSettings(move_block_frames=10, move_free_frames=5), TAU, 12.0, 24.0, GAMMA)
    r = mpc.step(*PATH_ROWS[:1], P, *PATH_ROWS[1:])
    assert r.ok and r.planned_u_rad.size == 100
    u = r.planned_u_rad
    for b in range(mpc.nu):
        seg = u[mpc.block_of == b]
        assert np.all(seg == seg[0])
    # the plan moves: it is not one held value
    assert np.ptp(u) > 0.1 * DEG


def test_the_blocked_plan_is_the_unblocked_qp_with_blocks_as_equality_rows(monkeypatch):
    """A third build: the unblocked condensed QP, captured, with u_i = u_{i-1} inside each
    block added as equality rows, solved by Clarabel directly (with the input offset and
    terminal weights, whose blocked forms are not shared code)."""
    captured = {}
    solve = qp.solve_qp

    def capture(P_, q, **kw):
        captured.update(P=P_, q=q, **kw)
        return solve(P_, q, **kw)

    state = MANY_ROWS
    opts = dict(r_u=5.0, q_term=3.0)          # r_u: each block's offset weighs its length
    monkeypatch.setattr(qp, "solve_qp", capture)
    free = LandingMPC(LandingMPCSettings(formulation="condensed", **opts), TAU, 12.0, 24.0, GAMMA, settings=TIGHT)
    assert free.step(*state[:1], P, *state[1:]).ok
    monkeypatch.setattr(qp, "solve_qp", solve)
    blocked = LandingMPC(LandingMPCSettings(move_block_frames=10, move_free_frames=5, **opts), TAU, 12.0, 24.0,
                         GAMMA, settings=TIGHT)
    r = blocked.step(*state[:1], P, *state[1:])
    assert r.ok
    n = captured["q"].size
    inside = np.flatnonzero(np.diff(blocked.block_of) == 0) + 1      # frames that repeat their block
    E = np.zeros((inside.size, n))
    E[np.arange(inside.size), inside] = 1.0
    E[np.arange(inside.size), inside - 1] = -1.0
    ref = solve(captured["P"], captured["q"], A_eq=E, b_eq=np.zeros(inside.size), A_in=captured["A_in"],
                b_in=captured["b_in"], lb=captured["lb"], ub=captured["ub"], scale=captured["scale"], settings=TIGHT)
    assert ref.ok
    assert np.abs(ref.x[:100] - r.planned_u_rad).max() < 1e-4 * DEG


def test_thinned_soft_rows_sit_on_every_sth_frame_and_the_last():
    mpc = LandingMPC(LandingMPCSettings(soft_row_frames=7), TAU, 12.0, 24.0, GAMMA)
    assert mpc.soft_frames.tolist() == list(range(0, 100, 7)) + [99]
    use, _ = mpc._fov_rows(P, 150)          # T over the plan 4.1-2.1 s: every soft frame has a row
    assert use.tolist() == mpc.soft_frames.tolist()
    use, _ = mpc._fov_rows(P, 300)          # t_f 8.1 s: past frame 385 the time to go is below 0.3 s
    T = P.t_f - (300 + use + 1) * TAU
    assert np.all(T >= 0.3) and set(use) <= set(mpc.soft_frames.tolist())
    assert LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA).soft_frames.tolist() == list(range(100))


def test_thinned_rows_weigh_each_slack_by_the_frames_it_stands_for(monkeypatch):
    """The exact penalty of a soft row stands for S frames: fov_penalty * S per degree, so an
    active band costs about what it costs on every frame."""
    seen = []
    solve = qp.solve_qp

    def capture(P_, q, **kw):
        seen.append(q)
        return solve(P_, q, **kw)

    monkeypatch.setattr(qp, "solve_qp", capture)
    for S in (1, 5):
        for form in ("sparse", "condensed"):
            cfg = LandingMPCSettings(formulation=form, soft_row_frames=S, fov_penalty=300.0)
            assert LandingMPC(cfg, TAU, 12.0, 24.0, GAMMA).step(*MANY_ROWS[:1], P, *MANY_ROWS[1:]).ok
            q = seen[-1]
            assert np.count_nonzero(q == 300.0 * S) > 0
            assert not np.any(q == 300.0 * (6 - S))          # the other setting's weight is absent


def test_thinned_rows_plan_near_the_full_rows_on_an_active_state():
    """Thinning changes the problem, not its character: on a state with active flight-path rows
    the first input moves by less than a degree and the plan keeps its field-of-view rows."""
    full = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA).step(*PATH_ROWS[:1], P, *PATH_ROWS[1:])
    cheap_mpc = LandingMPC(LandingMPCSettings(formulation="condensed", move_block_frames=10, soft_row_frames=5),
                           TAU, 12.0, 24.0, GAMMA)
    cheap = cheap_mpc.step(*PATH_ROWS[:1], P, *PATH_ROWS[1:])
    assert full.ok and cheap.ok
    assert abs(full.elevator_deg - cheap.elevator_deg) < 1.0
    assert cheap.terminal_violation < 0.5


@pytest.mark.parametrize("form", ["sparse", "condensed"])
def test_the_rate_limit_holds_from_block_to_block(form):
    """du_max_deg with blocks: the held input changes only at block starts, and there by at
    most the limit (which binds: without it the plan changes by more)."""
    kw = dict(formulation=form, move_block_frames=10, move_free_frames=5)
    state = MANY_ROWS
    free = LandingMPC(LandingMPCSettings(**kw), TAU, 12.0, 24.0, GAMMA, settings=TIGHT).step(*state[:1], P, *state[1:])
    mpc = LandingMPC(LandingMPCSettings(du_max_deg=0.3, **kw), TAU, 12.0, 24.0, GAMMA, settings=TIGHT)
    r = mpc.step(*state[:1], P, *state[1:])
    assert free.ok and r.ok
    steps = np.diff(np.r_[state[3], r.planned_u_rad]) / DEG
    assert np.abs(steps).max() <= 0.3 + 1e-6
    assert np.abs(np.diff(np.r_[state[3], free.planned_u_rad]) / DEG).max() > 0.6
    inside = np.flatnonzero(np.diff(mpc.block_of) == 0) + 1
    assert np.all(steps[inside] == 0.0)
