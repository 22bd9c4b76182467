"""The profile LU (sim/profile_lu.py) skips only subtractions of exact zeros, so its factors,
pivots and solutions are the dense LU's to the bit: checked on the kite's own iteration
matrices (6 and 24 tether segments, flying) and on random matrices of the same shape (a band,
a dense block, a border), including the cases that leave the profile (a pivot from deep in the
block, a border row that wins the pivot, a fully dense matrix) and complex ones."""
import numpy as np
import pytest
from numba import njit

from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.model.tether import TetherParameters
from kite_sim_ros.sim import radau_iia as radau
from kite_sim_ros.sim.profile_lu import FIRST, LOWER, RIGHT, find_profile, lu_factor, lu_solve
from kite_sim_ros.sim.simulator import Simulator


@njit
def dense_lu_factor(a, pivots):
    """The dense LU the profile LU replaced (LAPACK getrf's order of operations)."""
    n = a.shape[0]
    for k in range(n):
        p, big = k, abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                p, big = i, abs(a[i, k])
        pivots[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        inverse = 1.0 / a[k, k]
        for i in range(k + 1, n):
            factor = a[i, k] * inverse
            a[i, k] = factor
            if factor != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= factor * a[k, j]
    return True


@njit
def dense_lu_solve(lu, pivots, b):
    n = lu.shape[0]
    for k in range(n):
        p = pivots[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= lu[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * b[j]
        b[i] = s / lu[i, i]


@njit
def _factor(a, pivots, profile):
    return lu_factor(a, pivots, profile)


@njit
def _solve(a, pivots, profile, b):
    lu_solve(a, pivots, profile, b)


@njit
def _find_profile(jx, jv, profile):
    find_profile(jx, jv, profile)


@njit
def _jacobian(problem, memory):
    n2 = memory.y.shape[0] // 2
    radau.acceleration_jacobian(problem, memory.y[:n2], memory.y[n2:], memory.jx, memory.jv)


def both_ways(jx, jv, shift, rng):
    """Factor shift - jv - jx/shift (the solver's matrix) both ways and solve one right-hand
    side: the matrix, b, the dense and the profile results, and the profile found."""
    a = -jv - jx / shift
    a[np.diag_indices_from(a)] += shift
    profile = np.zeros((3, a.shape[0]), np.int64)
    _find_profile(jx, jv, profile)
    found = profile.copy()
    dense, sparse = a.copy(), a.copy()
    p_dense, p_sparse = np.zeros(a.shape[0], np.int64), np.zeros(a.shape[0], np.int64)
    ok_dense, ok_sparse = dense_lu_factor(dense, p_dense), _factor(sparse, p_sparse, profile)
    b = rng.standard_normal(a.shape[0]) * (1.0 + (1j if np.iscomplexobj(a) else 0.0))
    x_dense, x_sparse = b.copy(), b.copy()
    if ok_dense:
        dense_lu_solve(dense, p_dense, x_dense)
        _solve(sparse, p_sparse, profile, x_sparse)
    return a, b, (ok_dense, dense, p_dense, x_dense), (ok_sparse, sparse, p_sparse, x_sparse), found


def assert_same(a, b, dense, sparse):
    assert dense[0] == sparse[0]
    for d, s in zip(dense[1:], sparse[1:]):
        np.testing.assert_array_equal(s, d)
    if dense[0]:
        # and it is a solution, within the backward error of the LU's solve (Higham, Accuracy
        # and Stability of Numerical Algorithms, thm 9.4): |P(b - A x)| ≤ γ_3n |L||U||x|
        lu, pivots, x = sparse[1:]
        n = a.shape[0]
        order = np.arange(n)
        for k, p in enumerate(pivots):
            order[[k, p]] = order[[p, k]]
        lower, upper = np.tril(lu, -1) + np.eye(n), np.triu(lu)
        gamma = 3 * n * np.finfo(float).eps / (1 - 3 * n * np.finfo(float).eps)
        bound = gamma * (np.abs(lower) @ (np.abs(upper) @ np.abs(x)))
        # + the rounding of the residual's own evaluation, n eps (|A||x| + |b|)
        bound += n * np.finfo(float).eps * (np.abs(a) @ np.abs(x) + np.abs(b))[order]
        assert np.all(np.abs((b - a @ x)[order]) <= bound)


def structured(rng, n_chain, n_block, border_row=False, spread=1.0):
    """jx, jv of the kite's shape: a chain of 3×3 blocks, a dense block, the border column."""
    n = 3 * n_chain + n_block + 1
    pattern = np.zeros((n, n), bool)
    for p in range(n_chain):
        lo, hi = max(0, 3 * (p - 1)), min(n - 1, 3 * (p + 2))
        pattern[3 * p:3 * p + 3, lo:hi] = True
    tail = 3 * n_chain - 3
    pattern[tail:n - 1, tail:n - 1] = True
    pattern[:3 * n_chain + 3, n - 1] = True
    pattern[n - 1, n - 1] = True
    if border_row:
        pattern[n - 1, :3] = True
    jx = np.where(pattern, rng.standard_normal((n, n)) * spread ** rng.standard_normal((n, n)), 0.0)
    jv = np.where(pattern, rng.standard_normal((n, n)), 0.0)
    return jx, jv


@pytest.mark.parametrize("segments", [6, 24])
def test_the_kites_iteration_matrices_factor_as_the_dense_lu_does(segments):
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=30.0),
                    tether=TetherParameters(segments=segments))
    rng = np.random.default_rng(segments)
    for _ in range(25):
        sim.step(0.02)
    memory = sim.stepper.memory
    _jacobian(sim.problem, memory)
    jx, jv = memory.jx.copy(), memory.jv.copy()
    n = jx.shape[0]
    for h in (1e-4, 3e-3, 0.02, 0.2):
        for shift in (radau.U1 / h, complex(radau.ALPH, radau.BETA) / h):
            a, b, dense, sparse, found = both_ways(jx, jv, shift, rng)
            assert_same(a, b, dense, sparse)
    # the profile is the model's: the tether's band of 3×3 blocks, the kite's 18×18 block, and
    # between them the last tether particle and the kite particle it pulls (m1, the first)
    chain = 3 * (segments - 1)
    assert found[RIGHT, 0] == 5 and found[FIRST, 5] == 0 and found[LOWER, 0] == 5
    assert found[RIGHT, :chain - 3].max() < chain
    assert np.all(found[RIGHT, chain - 3:chain] >= chain + 2)
    assert np.all(found[RIGHT, chain:n - 1] == n - 2)
    assert found[LOWER, chain - 1] == chain + 2
    assert np.all(found[FIRST, chain + 3:n - 1] >= chain)


@pytest.mark.parametrize("seed", range(40))
def test_random_matrices_of_the_kites_shape_factor_as_the_dense_lu_does(seed):
    rng = np.random.default_rng(seed)
    n_chain, n_block = int(rng.integers(1, 12)), int(rng.integers(1, 20))
    jx, jv = structured(rng, n_chain, n_block, border_row=seed % 3 == 0,
                        spread=10.0 if seed % 2 else 1.0)
    # a small shift: pivots come from anywhere in the profile; some seeds let the border row win
    if seed % 5 == 0:
        jx[-1, 0] = jv[-1, 0] = 1e6
    for shift in (0.05 * (1 + seed % 4), 3.0, complex(0.3, 1.7)):
        a, b, dense, sparse, _ = both_ways(jx, jv, shift, rng)
        assert_same(a, b, dense, sparse)


def test_a_border_row_that_wins_a_pivot_turns_the_rest_dense_and_still_agrees():
    rng = np.random.default_rng(7)
    jx, jv = structured(rng, 6, 18, border_row=True)
    jx[-1, :3] = 1e8                                   # the border row is the first pivot
    a, b, dense, sparse, _ = both_ways(jx, jv, 1.0, rng)
    assert dense[2][0] == a.shape[0] - 1
    assert_same(a, b, dense, sparse)


def test_a_dense_matrix_and_a_singular_one():
    rng = np.random.default_rng(3)
    jx, jv = rng.standard_normal((30, 30)), rng.standard_normal((30, 30))
    a, b, dense, sparse, found = both_ways(jx, jv, 0.5, rng)
    assert np.all(found[FIRST, :-1] == 0) and np.all(found[RIGHT, :-2] == 28)
    assert_same(a, b, dense, sparse)
    jx, jv = structured(rng, 4, 6)
    jx[:, 4], jv[:, 4] = 0.0, 0.0                      # column 4 zero but for the shift:
    jv[4, 4] = 2.0                                     # its diagonal 2 - 2 = 0 exactly
    a, b, dense, sparse, _ = both_ways(jx, jv, 2.0, rng)
    assert not dense[0] and not sparse[0]
    np.testing.assert_array_equal(sparse[2][:5], dense[2][:5])
