"""The second-order systems ẍ = a(x, ẋ) the Radau IIA solver integrates, and the two functions it
asks of each: acceleration(problem, x, v, out) and acceleration_jacobian(problem, x, v, jx, jv)
(∂a/∂x and ∂a/∂v). Each problem is a NamedTuple; numba's overload picks the implementation by
its type at compile time, so the solver is compiled (and cached) once per problem kind.

- KiteProblem: the kite, tether and winch of model/dynamics.py with x = (positions, l_t) and
  v = (velocities, v_ro); the inputs array may change between calls.
- LinearOscillator: a = -K x - C v, whose exact solution is known (the order test).
"""
from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

from ..model.dynamics import ModelArrays, Workspace, make_workspace, state_derivative
from ..model.jacobian import JacobianWorkspace, acceleration_jacobian_blocks, make_jacobian_workspace


class KiteProblem(NamedTuple):
    m: ModelArrays
    inputs: np.ndarray      # the step's inputs (dynamics.IN_*), held over a call
    w: Workspace
    jw: JacobianWorkspace
    y: np.ndarray           # the model's state layout, scratch
    yd: np.ndarray


class LinearOscillator(NamedTuple):
    stiffness: np.ndarray   # K (n2, n2)
    damping: np.ndarray     # C (n2, n2)


def kite_problem(m: ModelArrays, inputs: np.ndarray, n_particles: int) -> KiteProblem:
    n = 6 * n_particles + 2
    return KiteProblem(m, inputs, make_workspace(m.n_segments), make_jacobian_workspace(),
                       np.zeros(n), np.zeros(n))


def to_solver_layout(y: np.ndarray) -> np.ndarray:
    """The model's [p | v | l_t | v_ro] as the solver's [p, l_t | v, v_ro]."""
    n3 = (y.shape[0] - 2) // 2
    return np.concatenate([y[:n3], y[2 * n3:2 * n3 + 1], y[n3:2 * n3], y[2 * n3 + 1:]])


def to_model_layout(x: np.ndarray) -> np.ndarray:
    """The inverse of to_solver_layout (a new array)."""
    return x[_model_order(x.shape[0])]


@functools.lru_cache(maxsize=None)
def _model_order(n: int) -> np.ndarray:
    """Where each entry of the model's layout is in the solver's (one gather per step instead of
    a concatenation of four slices, half the time)."""
    order = to_solver_layout(np.arange(n)).argsort()
    order.flags.writeable = False           # shared by every caller
    return order


@njit(cache=True, inline='always')
def fill_model_state(x, v, y):
    n3 = x.shape[0] - 1
    for k in range(n3):
        y[k] = x[k]
        y[n3 + k] = v[k]
    y[2 * n3] = x[n3]
    y[2 * n3 + 1] = v[n3]


@njit(cache=True, inline='always')
def kite_acceleration(problem, x, v, out):
    """(v̇ of every particle, v̇_ro) from state_derivative (docs/model.md §7)."""
    y, yd = problem.y, problem.yd
    n3 = x.shape[0] - 1
    fill_model_state(x, v, y)
    state_derivative(y, problem.inputs, problem.m, problem.w, yd)
    for k in range(n3):
        out[k] = yd[n3 + k]
    out[n3] = yd[2 * n3 + 1]


@njit(cache=True, inline='always')
def kite_acceleration_jacobian(problem, x, v, jx, jv):
    fill_model_state(x, v, problem.y)
    acceleration_jacobian_blocks(problem.y, problem.inputs, problem.m, problem.w, problem.jw,
                                 jx, jv)


@njit(cache=True)
def linear_acceleration(problem, x, v, out):
    k, c = problem.stiffness, problem.damping
    for i in range(out.shape[0]):
        acc = 0.0
        for j in range(x.shape[0]):
            acc -= k[i, j] * x[j] + c[i, j] * v[j]
        out[i] = acc


@njit(cache=True)
def linear_acceleration_jacobian(problem, x, v, jx, jv):
    for i in range(jx.shape[0]):
        for j in range(jx.shape[1]):
            jx[i, j] = -problem.stiffness[i, j]
            jv[i, j] = -problem.damping[i, j]


def acceleration(problem, x, v, out):
    """a(x, v) into out."""
    raise NotImplementedError("compiled only: see the overload")


def acceleration_jacobian(problem, x, v, jx, jv):
    """∂a/∂x into jx and ∂a/∂v into jv."""
    raise NotImplementedError("compiled only: see the overload")


def _kind(problem):
    return getattr(problem, "instance_class", None)


@overload(acceleration)
def _acceleration(problem, x, v, out):
    if _kind(problem) is KiteProblem:
        return lambda problem, x, v, out: kite_acceleration(problem, x, v, out)
    if _kind(problem) is LinearOscillator:
        return lambda problem, x, v, out: linear_acceleration(problem, x, v, out)
    return None


@overload(acceleration_jacobian)
def _acceleration_jacobian(problem, x, v, jx, jv):
    if _kind(problem) is KiteProblem:
        return lambda problem, x, v, jx, jv: kite_acceleration_jacobian(problem, x, v, jx, jv)
    if _kind(problem) is LinearOscillator:
        return lambda problem, x, v, jx, jv: linear_acceleration_jacobian(problem, x, v, jx, jv)
    return None
