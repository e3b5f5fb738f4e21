"""The stage-wise ordering of the transcription (moto_exu.manoeuvre.stagewise): the same NLP
as the transcription's, in the block layout of casadi's fatrop interface."""

import casadi as ca
import numpy as np
import pytest

from moto_exu.manoeuvre.problem import ManoeuvreSettings
from moto_exu.manoeuvre.solver import ManoeuvreProblem
from moto_exu.manoeuvre.stagewise import stagewise
from moto_exu.params.motorcycle import load_bike
from moto_exu.track import Arc, Clothoid, Straight, build_strip, canonical


@pytest.fixture(scope="module")
def bike():
    return load_bike("aprilia_250_1998")


@pytest.fixture(scope="module")
def problem():
    """A short open bend on an 8 m mesh (14 intervals); the reference path (nothing to
    compile: the transcription is the same)."""
    strip = build_strip([Straight(40.0), Clothoid(10.0, 1 / 50.0), Arc(25.0, 1 / 50.0),
                         Clothoid(10.0, 0.0), Straight(25.0)], width_left=5.0, width_right=5.0,
                        name="bend", ds=1.0)
    return ManoeuvreProblem(strip, ManoeuvreSettings(mode="open", u0=30.0, mesh_step=8.0),
                            solver="reference")


@pytest.fixture(scope="module")
def sw(problem):
    return stagewise(problem.tr)


@pytest.fixture(scope="module")
def at_guess(problem, sw, bike):
    """Both NLPs evaluated at the quasi-steady guess: (f, g) of the transcription and of
    the stage-wise NLP."""
    p, w = problem.parameters(bike), problem.initial_guess(bike)
    fs = ca.Function("fs", [sw.nlp["x"], sw.nlp["p"]], [sw.nlp["f"], sw.nlp["g"]])
    f1, g1 = fs(sw.from_transcription(w), p)
    f0, g0 = problem.tr.cost_fn(w, p), problem.tr.g_fn(w, p)
    return (float(f0), np.array(g0).ravel()), (float(f1), np.array(g1).ravel())


def test_round_trip_of_the_decision_vector(problem, sw, bike):
    w = problem.initial_guess(bike)
    assert np.array_equal(sw.to_transcription(sw.from_transcription(w)), w)


def test_every_transcription_row_appears_once(problem, sw):
    rows = np.sort(sw.rows[sw.rows >= 0])
    assert np.array_equal(rows, np.arange(len(problem.tr.lbg)))


def test_objective_equals_the_transcriptions(at_guess):
    (f0, _), (f1, _) = at_guess
    assert f1 == pytest.approx(f0, rel=1e-14)


def test_constraints_equal_the_transcriptions(sw, at_guess):
    (_, g0), (_, g1) = at_guess
    keep = sw.rows >= 0
    assert np.max(np.abs(g1[keep] - g0[sw.rows[keep]])) < 1e-12


def test_gaps_close_on_a_transcription_point(sw, at_guess):
    (_, g1) = at_guess[1]
    assert np.max(np.abs(g1[sw.rows < 0])) == 0.0


def test_bounds_follow_the_permutation(problem, sw):
    keep = sw.rows >= 0
    tr = problem.tr
    assert np.array_equal(np.c_[sw.lbg[keep], sw.ubg[keep]],
                          np.c_[tr.lbg[sw.rows[keep]], tr.ubg[sw.rows[keep]]])


def _blocks(sw):
    """Boolean masks of the Jacobian's allowed entries (gap identity, [A B], [C D]) and of
    the Hessian's stage blocks, from the declared structure."""
    s = sw.structure
    nz, ng = sw.nlp["x"].numel(), sw.nlp["g"].numel()
    J, H = np.zeros((ng, nz), bool), np.zeros((nz, nz), bool)
    r = c = 0
    for k in range(s["N"] + 1):
        n = s["nx"][k] + s["nu"][k]
        H[c:c + n, c:c + n] = True
        if k < s["N"]:
            nx1 = s["nx"][k + 1]
            J[r:r + nx1, c:c + n] = True
            J[r:r + nx1, c + n:c + n + nx1] = True
            r += nx1
        J[r:r + s["ng"][k], c:c + n] = True
        r, c = r + s["ng"][k], c + n
    assert (r, c) == (ng, nz)
    return J, H


def test_jacobian_fits_the_stage_blocks(sw):
    J_ok, _ = _blocks(sw)
    sp = ca.jacobian(sw.nlp["g"], sw.nlp["x"]).sparsity()
    J = np.array(ca.DM(sp, 1)) > 0
    assert not np.any(J & ~J_ok)


def test_hessian_fits_the_stage_blocks(sw):
    """casadi's fatrop interface keeps only the stage blocks of the Lagrangian's Hessian: an
    entry coupling two stages would be dropped without a word."""
    _, H_ok = _blocks(sw)
    lam = ca.MX.sym("lam", sw.nlp["g"].numel())
    lag = sw.nlp["f"] + ca.dot(lam, sw.nlp["g"])
    sp = ca.hessian(lag, sw.nlp["x"])[0].sparsity()
    H = np.array(ca.DM(sp, 1)) > 0
    assert not np.any(H & ~H_ok)


def test_periodic_lap_is_refused():
    prob = ManoeuvreProblem(canonical.circle(), ManoeuvreSettings(mode="lap", mesh_step=50.0),
                            solver="reference")
    with pytest.raises(ValueError, match="periodic"):
        stagewise(prob.tr)


@pytest.mark.slow
def test_ipopt_on_the_stagewise_nlp_finds_the_same_lap(problem, sw, bike):
    """Cross-check of the ordering: IPOPT on both NLPs, the same lap time."""
    ref = problem.solve(bike)
    p = problem.parameters(bike)
    solver = ca.nlpsol("sw", "ipopt", sw.nlp, {"print_time": False, "ipopt": {
        "tol": 1e-8, "constr_viol_tol": 1e-8, "mu_strategy": "adaptive", "print_level": 0,
        "sb": "yes"}})
    sol = solver(x0=sw.from_transcription(problem.initial_guess(bike)), p=p, lbx=sw.lbx,
                 ubx=sw.ubx, lbg=sw.lbg, ubg=sw.ubg)
    assert solver.stats()["success"]
    assert float(sol["f"]) == pytest.approx(ref.meta["objective"], abs=1e-7)
