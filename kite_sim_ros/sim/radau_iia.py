"""Radau IIA of order 5 (three stages) for second-order systems ẋ = v, v̇ = a(x, v), compiled
with numba and persistent across calls: one call integrates one control step.

It follows Hairer's RADAU5 (Hairer & Wanner, Solving Ordinary Differential Equations II, 2nd ed.,
§IV.8, and its Fortran code radau5.f), case "IJOB 11" (identity mass, full Jacobian, M1 = M2 = n/2):
- the stage system is solved by simplified Newton on the transformed variables W = T⁻¹Z, where
  T⁻¹A⁻¹T = diag(γ̂, [[α̂, -β̂], [β̂, α̂]]): one real and one complex linear system per iteration
  (IV.8.15-8.16); each is (λ/h·I - J) with J = [[0, I], [∂a/∂x, ∂a/∂v]], which the second-order
  structure reduces to (λ/h·I - ∂a/∂v - (h/λ)∂a/∂x) of the size of v (RADAU5's M1 option),
  factored by LU within the matrix's profile (sim/profile_lu.py), the complex one in complex
  arithmetic;
- Newton stops on the contraction rate Θ (IV.8.10-8.12): converged when Θ/(1-Θ)·|ΔW| ≤ fnewt,
  fnewt = max(10 uround/rtol, min(0.03, rtol^½)); divergence (Θ ≥ 0.99) or too slow a rate
  halves or cuts the step; at most nit = 7 iterations;
- starting values extrapolated from the collocation polynomial of the last step (IV.8.5);
- the error estimate err = (γ̂/h·I - J)⁻¹ (f(y₀) + (d₁z₁ + d₂z₂ + d₃z₃)/h) (IV.8.19-8.20: the
  embedded difference filtered by (I - hγ₀J)⁻¹, γ₀ = 1/γ̂), with the second trial (f at y₀ + err) on a first or rejected step;
- the step size h·fac·err^(-1/4), fac = 0.9(1 + 2nit)/(newt + 2nit), within 1/fac2..1/fac1, with
  Gustafsson's predictive controller (IV.8.25) after the first accepted step;
- a new Jacobian only when the last Newton rate exceeded thet, a new factorisation only when h
  changes (RADAU5 keeps h while the proposal is within quot1..quot2 of it);
- Hairer's tolerance transformation rtol' = 0.1 rtol^(2/3), atol' = atol·rtol'/rtol.

Where it differs, for stepping once per control step with inputs held over the step:
- persistence: h, the Jacobian, the factorisations, the collocation polynomial and the
  controller's history survive between calls; f(y₀) is evaluated afresh at each call's start
  because the inputs may have changed (the old Jacobian stays a simplified-Newton matrix, and
  the Newton rate decides whether it is still good enough);
- steps end on t_end: the proposal is spread evenly over the rest of the call's interval
  (ceil((t_end - t)/h_new) equal steps), so a steady h divides the control step and keeps its
  factorisation from call to call instead of a truncated last step forcing two new ones;
- a step size below `min_step` (or 10 uround |t|), `max_steps` steps, five singular matrices
  or a non-finite state end the call with a failure status and the state of the last accepted
  step; the caller restarts (first=True) from its last good state.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..model.kernel import kernel
from .profile_lu import find_profile, lu_factor, lu_solve, row_dot
from .second_order import acceleration, acceleration_jacobian

# Radau IIA (3 stages): nodes, the transformation T and T⁻¹ of A⁻¹ and its eigenvalues
# (radau5.f), and the error-estimate weights dd = (e1, e2, e3)/γ₀.
SQ6 = math.sqrt(6.0)
C1 = (4.0 - SQ6) / 10.0
C2 = (4.0 + SQ6) / 10.0
C1M1, C2M1, C1MC2 = C1 - 1.0, C2 - 1.0, C1 - C2
DD1 = -(13.0 + 7.0 * SQ6) / 3.0
DD2 = (-13.0 + 7.0 * SQ6) / 3.0
DD3 = -1.0 / 3.0
_CBRT81, _CBRT9 = 81.0 ** (1.0 / 3.0), 9.0 ** (1.0 / 3.0)
U1 = 30.0 / (6.0 + _CBRT81 - _CBRT9)                      # γ̂, the real eigenvalue of A⁻¹
_ALPH = (12.0 - _CBRT81 + _CBRT9) / 60.0
_BETA = (_CBRT81 + _CBRT9) * math.sqrt(3.0) / 60.0
ALPH = _ALPH / (_ALPH ** 2 + _BETA ** 2)                  # α̂ + iβ̂, the complex pair of A⁻¹
BETA = _BETA / (_ALPH ** 2 + _BETA ** 2)
T11, T12, T13 = 9.1232394870892942792e-02, -0.14125529502095420843, -3.0029194105147424492e-02
T21, T22, T23 = 0.24171793270710701896, 0.20412935229379993199, 0.38294211275726193779
T31, T32, T33 = 0.96604818261509293619, 1.0, 0.0
TI11, TI12, TI13 = 4.3255798900631553510, 0.33919925181580986954, 0.54177053993587487119
TI21, TI22, TI23 = -4.1787185915519047273, -0.32768282076106238708, 0.47662355450055045196
TI31, TI32, TI33 = -0.50287263494578687595, 2.5719269498556054292, -0.59603920482822492497
UROUND = 1e-16
NIT = 7
SAFE = 0.9

# Scalars kept between calls (RadauMemory.s) ...
(S_T, S_H, S_HOLD, S_HACC, S_ERRACC, S_FACCON, S_THETA, S_HFACT, S_RTOL, S_FNEWT, S_THET,
 S_FACL, S_FACR, S_QUOT1, S_QUOT2, S_MIN_STEP) = range(16)
N_SCALARS = 16
# ... flags and settings (RadauMemory.flags) ...
F_FIRST, F_HAVE_JACOBIAN, F_HAVE_LU, F_ACCEPTED, F_MAX_STEPS, F_FIXED_STEP = range(6)
N_FLAGS = 6
# ... and what the last call cost (RadauMemory.count).
(C_STEPS, C_ACCEPTED, C_REJECTED, C_NEWTON_FAILURES, C_RHS, C_JACOBIANS, C_FACTORISATIONS,
 C_STATUS) = range(8)
N_COUNTS = 8
(STATUS_OK, STATUS_MAX_STEPS, STATUS_STEP_FLOOR, STATUS_SINGULAR, STATUS_NO_CONVERGENCE,
 STATUS_NON_FINITE) = range(6)
STATUS_MESSAGES = ("", "more than max_steps steps in one call", "step size fell below min_step",
                   "singular iteration matrix five times in a row",
                   "Newton iteration failed at the fixed step", "non-finite state")


class RadauMemory(NamedTuple):
    """Everything the solver keeps between calls; y = (x, v) of size n = 2 n2."""
    y: np.ndarray
    y0: np.ndarray          # f(y) at the start of the next step
    z: np.ndarray           # (3, n) stage increments Z_i
    w: np.ndarray           # (3, n) transformed increments W = T⁻¹ Z
    cont: np.ndarray        # (3, n) collocation polynomial of the last accepted step
    work: np.ndarray        # (2, n) scratch
    scal: np.ndarray        # atol' + rtol'|y|
    atol: np.ndarray        # transformed absolute tolerances
    jx: np.ndarray          # (n2, n2) ∂a/∂x
    jv: np.ndarray          # (n2, n2) ∂a/∂v
    e1: np.ndarray          # (n2, n2) LU of γ̂/h I - ∂a/∂v - (h/γ̂) ∂a/∂x
    e2: np.ndarray          # (n2, n2) complex LU of the same with α̂ + iβ̂
    ip1: np.ndarray
    ip2: np.ndarray
    profile: np.ndarray     # (3, n2) where the Jacobian's v block is not zero (profile_lu.py)
    profile1: np.ndarray    # (3, n2) the same of e1's and e2's factors
    profile2: np.ndarray
    cx: np.ndarray          # (n2,) complex scratch
    cv: np.ndarray          # (n2,) complex scratch
    s: np.ndarray           # scalars S_*
    flags: np.ndarray       # flags F_*
    count: np.ndarray       # counters C_* of the last call


def make_memory(y0, atol, rtol, h0, thet=0.09, fac1=0.15, fac2=10.0, quot1=0.99, quot2=1.5,
                min_step=1e-9, max_steps=20000, fixed_step=False) -> RadauMemory:
    """A fresh solver state at y0 (solver layout, x then v) with Hairer's tolerance transformation;
    fac1/fac2 bound h_new/h from below/above (RADAU5's WORK(8), WORK(9)). fixed_step: each call
    is one step of t_end - t, accepted whatever the error estimate (for measuring the order)."""
    y0 = np.array(y0, dtype=float)
    n = y0.shape[0]
    n2 = n // 2
    rtol_t = 0.1 * rtol ** (2.0 / 3.0)
    mem = RadauMemory(
        y=y0, y0=np.zeros(n), z=np.zeros((3, n)), w=np.zeros((3, n)), cont=np.zeros((3, n)),
        work=np.zeros((2, n)), scal=np.zeros(n), atol=np.asarray(atol, float) * rtol_t / rtol,
        jx=np.zeros((n2, n2)), jv=np.zeros((n2, n2)), e1=np.zeros((n2, n2)),
        e2=np.zeros((n2, n2), dtype=np.complex128), ip1=np.zeros(n2, np.int64),
        ip2=np.zeros(n2, np.int64), profile=np.zeros((3, n2), np.int64),
        profile1=np.zeros((3, n2), np.int64), profile2=np.zeros((3, n2), np.int64),
        cx=np.zeros(n2, np.complex128),
        cv=np.zeros(n2, np.complex128), s=np.zeros(N_SCALARS), flags=np.zeros(N_FLAGS, np.int64),
        count=np.zeros(N_COUNTS, np.int64))
    s = mem.s
    s[S_H], s[S_FACCON], s[S_THETA], s[S_RTOL] = h0, 1.0, thet, rtol_t
    s[S_FNEWT] = max(10.0 * UROUND / rtol_t, min(0.03, math.sqrt(rtol_t)))
    s[S_THET], s[S_FACL], s[S_FACR] = thet, 1.0 / fac1, 1.0 / fac2
    s[S_QUOT1], s[S_QUOT2], s[S_MIN_STEP] = quot1, quot2, min_step
    mem.flags[F_FIRST], mem.flags[F_MAX_STEPS], mem.flags[F_FIXED_STEP] = 1, max_steps, fixed_step
    update_scale(mem)
    return mem


@njit(cache=True, inline='always')
def update_scale(mem):
    """scal = atol' + rtol'|y|, the weights of every norm (RADAU5's SCAL)."""
    r = mem.s[S_RTOL]
    for i in range(mem.y.shape[0]):
        mem.scal[i] = mem.atol[i] + r * abs(mem.y[i])


@njit(cache=True, inline='always')
def rhs(problem, y, out):
    """f(y) = (v, a(x, v)) of the second-order system."""
    n2 = y.shape[0] // 2
    for i in range(n2):
        out[i] = y[n2 + i]
    acceleration(problem, y[:n2], y[n2:], out[n2:])


@njit(cache=True, inline='always')
def factorise(mem, h):
    """LU of E1 = γ̂/h - ∂a/∂v - (h/γ̂)∂a/∂x and of E2 with α̂ + iβ̂ (RADAU5's DECOMR/DECOMC, M1 > 0)."""
    jx, jv, e1, e2 = mem.jx, mem.jv, mem.e1, mem.e2
    fac1 = U1 / h
    gamma = complex(ALPH / h, BETA / h)
    inv_fac1, inv_gamma = 1.0 / fac1, 1.0 / gamma
    n2 = jx.shape[0]
    for i in range(n2):
        for j in range(n2):
            e1[i, j] = -jv[i, j] - jx[i, j] * inv_fac1
            e2[i, j] = -jv[i, j] - jx[i, j] * inv_gamma
        e1[i, i] += fac1
        e2[i, i] += gamma
    mem.s[S_HFACT] = h
    profile, profile1, profile2 = mem.profile, mem.profile1, mem.profile2
    for r in range(3):
        for i in range(n2):
            profile1[r, i] = profile2[r, i] = profile[r, i]
    return lu_factor(e1, mem.ip1, profile1) and lu_factor(e2, mem.ip2, profile2)


@njit(cache=True, inline='always')
def solve_real(mem, r):
    """(γ̂/h_f I - J) Δ = r in place for r = (r_x, r_v), by the reduction to the v block."""
    n2 = mem.jx.shape[0]
    fac1 = U1 / mem.s[S_HFACT]
    jx = mem.jx
    for i in range(n2):
        r[n2 + i] += row_dot(jx, mem.profile, i, r, 0.0) / fac1
    lu_solve(mem.e1, mem.ip1, mem.profile1, r[n2:])
    for i in range(n2):
        r[i] = (r[i] + r[n2 + i]) / fac1


@njit(cache=True, inline='always')
def solve_complex(mem, re, im):
    """((α̂ + iβ̂)/h_f I - J) Δ = re + i·im in place, reduced to the v block like solve_real."""
    n2 = mem.jx.shape[0]
    gamma = complex(ALPH, BETA) / mem.s[S_HFACT]
    jx, cx, cv = mem.jx, mem.cx, mem.cv
    for i in range(n2):
        cx[i] = complex(re[i], im[i]) / gamma
    for i in range(n2):
        cv[i] = complex(re[n2 + i], im[n2 + i]) + row_dot(jx, mem.profile, i, cx, 0.0j)
    lu_solve(mem.e2, mem.ip2, mem.profile2, cv)
    for i in range(n2):
        x = cx[i] + cv[i] / gamma
        re[i], im[i] = x.real, x.imag
        re[n2 + i], im[n2 + i] = cv[i].real, cv[i].imag


@njit(cache=True, inline='always')
def starting_values(mem, h):
    """Z from the last step's collocation polynomial at the new nodes (IV.8.5), zero at the start."""
    z, w, cont = mem.z, mem.w, mem.cont
    n = z.shape[1]
    if mem.flags[F_FIRST]:
        z[:, :] = 0.0
        w[:, :] = 0.0
        return
    c3q = h / mem.s[S_HOLD]
    c1q, c2q = C1 * c3q, C2 * c3q
    for i in range(n):
        ak1, ak2, ak3 = cont[0, i], cont[1, i], cont[2, i]
        z1 = c1q * (ak1 + (c1q - C2M1) * (ak2 + (c1q - C1M1) * ak3))
        z2 = c2q * (ak1 + (c2q - C2M1) * (ak2 + (c2q - C1M1) * ak3))
        z3 = c3q * (ak1 + (c3q - C2M1) * (ak2 + (c3q - C1M1) * ak3))
        z[0, i], z[1, i], z[2, i] = z1, z2, z3
        w[0, i] = TI11 * z1 + TI12 * z2 + TI13 * z3
        w[1, i] = TI21 * z1 + TI22 * z2 + TI23 * z3
        w[2, i] = TI31 * z1 + TI32 * z2 + TI33 * z3


@njit(cache=True, inline='always')
def newton(problem, mem, h):
    """Simplified Newton on the transformed stage equations (IV.8.10-8.16). Returns (code, newt,
    factor): code 0 converged, 1 diverged (halve h), 2 too slow (h times factor)."""
    y, z, w, s, stage, scal = mem.y, mem.z, mem.w, mem.s, mem.work[0], mem.scal
    n = y.shape[0]
    fac1 = U1 / h
    alphn, betan = ALPH / h, BETA / h
    fnewt = s[S_FNEWT]
    s[S_FACCON] = max(s[S_FACCON], UROUND) ** 0.8
    theta, dynold, thqold = s[S_THET], 1.0, 1.0
    newt = 0
    while True:
        if newt >= NIT:
            s[S_THETA] = theta
            return 1, newt, 0.5
        for k in range(3):                       # F(Y + Z_k) into z[k]
            for i in range(n):
                stage[i] = y[i] + z[k, i]
            rhs(problem, stage, z[k])
        mem.count[C_RHS] += 3
        for i in range(n):                       # T⁻¹ F, then minus Λ W / h
            a1, a2, a3 = z[0, i], z[1, i], z[2, i]
            z[0, i] = TI11 * a1 + TI12 * a2 + TI13 * a3 - fac1 * w[0, i]
            r2 = TI21 * a1 + TI22 * a2 + TI23 * a3
            r3 = TI31 * a1 + TI32 * a2 + TI33 * a3
            z[1, i] = r2 - alphn * w[1, i] + betan * w[2, i]
            z[2, i] = r3 - alphn * w[2, i] - betan * w[1, i]
        solve_real(mem, z[0])
        solve_complex(mem, z[1], z[2])
        newt += 1
        dyno = 0.0
        for i in range(n):
            dyno += (z[0, i] / scal[i]) ** 2 + (z[1, i] / scal[i]) ** 2 + (z[2, i] / scal[i]) ** 2
        dyno = math.sqrt(dyno / (3 * n))
        if not math.isfinite(dyno):
            s[S_THETA] = theta
            return 1, newt, 0.5
        if 1 < newt < NIT:
            thq = dyno / dynold
            theta = thq if newt == 2 else math.sqrt(thq * thqold)
            thqold = thq
            if theta < 0.99:
                s[S_FACCON] = theta / (1.0 - theta)
                dyth = s[S_FACCON] * dyno * theta ** (NIT - 1 - newt) / fnewt
                if dyth >= 1.0:                  # would not converge in time: a smaller step
                    qnewt = max(1e-4, min(20.0, dyth))
                    s[S_THETA] = theta
                    return 2, newt, 0.8 * qnewt ** (-1.0 / (4.0 + NIT - 1 - newt))
            else:
                s[S_THETA] = theta
                return 1, newt, 0.5
        dynold = max(dyno, UROUND)
        for i in range(n):                       # W += ΔW, Z = T W
            w1, w2, w3 = w[0, i] + z[0, i], w[1, i] + z[1, i], w[2, i] + z[2, i]
            w[0, i], w[1, i], w[2, i] = w1, w2, w3
            z[0, i] = T11 * w1 + T12 * w2 + T13 * w3
            z[1, i] = T21 * w1 + T22 * w2 + T23 * w3
            z[2, i] = T31 * w1 + T32 * w2 + T33 * w3
        if s[S_FACCON] * dyno <= fnewt:
            s[S_THETA] = theta
            return 0, newt, 1.0


@njit(cache=True, inline='always')
def weighted_rms(v, scal):
    acc = 0.0
    for i in range(v.shape[0]):
        acc += (v[i] / scal[i]) ** 2
    return max(math.sqrt(acc / v.shape[0]), 1e-10)


@njit(cache=True, inline='always')
def error_estimate(problem, mem, h, first_or_rejected):
    """err = |(γ̂/h - J)⁻¹ (f(y₀) + Σ e_i z_i / h)| (IV.8.19-8.20, RADAU5's ESTRAD), and the second
    trial with f(y₀ + err) when the first is ≥ 1 on a first or rejected step."""
    z, y, f2, cont = mem.z, mem.y, mem.work[0], mem.work[1]
    n = y.shape[0]
    hee1, hee2, hee3 = DD1 / h, DD2 / h, DD3 / h
    for i in range(n):
        f2[i] = hee1 * z[0, i] + hee2 * z[1, i] + hee3 * z[2, i]
        cont[i] = f2[i] + mem.y0[i]
    solve_real(mem, cont)
    err = weighted_rms(cont, mem.scal)
    if err < 1.0 or not first_or_rejected:
        return err
    for i in range(n):
        cont[i] += y[i]
    rhs(problem, cont, mem.w[0])                 # w[0] is free again after convergence ...
    mem.count[C_RHS] += 1
    for i in range(n):
        cont[i] = mem.w[0, i] + f2[i]
    solve_real(mem, cont)
    return weighted_rms(cont, mem.scal)


@njit(cache=True, inline='always')
def accept(mem, h):
    """y ← y + Z₃ and the collocation polynomial of the step for the next starting values."""
    z, cont, y = mem.z, mem.cont, mem.y
    for i in range(y.shape[0]):
        z1, z2, z3 = z[0, i], z[1, i], z[2, i]
        y[i] += z3
        cont[0, i] = (z2 - z3) / C2M1
        ak = (z1 - z2) / C1MC2
        acont3 = (ak - z1 / C1) / C2
        cont[1, i] = (ak - cont[0, i]) / C1M1
        cont[2, i] = cont[1, i] - acont3
    mem.s[S_HOLD] = h
    mem.s[S_T] += h
    update_scale(mem)


@njit(cache=True, inline='always')
def fit_to_interval(h, remaining, quot1):
    """The step that divides the rest of the interval evenly and is closest below h (a last step
    may stretch h by 1/quot1, as RADAU5's)."""
    if remaining <= h / quot1:
        return remaining
    return remaining / math.ceil(remaining / h)


@kernel
def advance(problem, mem, t_end):
    """Integrate from mem.s[S_T] to t_end; returns a STATUS_* code and leaves what it cost in
    mem.count. On failure the state is that of the last accepted step."""
    s, flags, count = mem.s, mem.flags, mem.count
    count[:] = 0
    y = mem.y
    n = y.shape[0]
    t = s[S_T]
    if t_end - t <= 0.0:
        return STATUS_OK
    rhs(problem, y, mem.y0)
    count[C_RHS] += 1
    fixed = flags[F_FIXED_STEP] == 1
    h = t_end - t if fixed else fit_to_interval(s[S_H], t_end - t, s[S_QUOT1])
    need_jacobian = flags[F_HAVE_JACOBIAN] == 0 or s[S_THETA] > s[S_THET]
    need_lu = flags[F_HAVE_LU] == 0 or abs(h - s[S_HFACT]) > 1e-9 * h
    jacobian_fresh = False        # computed at this step's start point (RADAU5's CALJAC)
    reject = False
    singular = 0
    while True:
        if need_jacobian:
            acceleration_jacobian(problem, y[:n // 2], y[n // 2:], mem.jx, mem.jv)
            find_profile(mem.jx, mem.jv, mem.profile)
            count[C_JACOBIANS] += 1
            flags[F_HAVE_JACOBIAN] = 1
            jacobian_fresh, need_jacobian, need_lu = True, False, True
        if need_lu:
            count[C_FACTORISATIONS] += 1
            need_lu = False
            if not factorise(mem, h):
                flags[F_HAVE_LU] = 0
                singular += 1
                if singular >= 5:
                    count[C_STATUS] = STATUS_SINGULAR
                    return STATUS_SINGULAR
                h *= 0.5
                reject, need_lu = True, True
                need_jacobian = not jacobian_fresh
                continue
            flags[F_HAVE_LU] = 1
        if count[C_STEPS] >= flags[F_MAX_STEPS]:
            count[C_STATUS] = STATUS_MAX_STEPS
            return STATUS_MAX_STEPS
        if h < s[S_MIN_STEP] or 0.1 * h <= abs(t) * UROUND:
            count[C_STATUS] = STATUS_STEP_FLOOR
            return STATUS_STEP_FLOOR
        count[C_STEPS] += 1
        starting_values(mem, h)
        code, newt, factor = newton(problem, mem, h)
        if code != 0:
            count[C_NEWTON_FAILURES] += 1
            if fixed:
                count[C_STATUS] = STATUS_NO_CONVERGENCE
                return STATUS_NO_CONVERGENCE
            h *= factor
            reject, need_lu = True, True
            need_jacobian = not jacobian_fresh
            continue
        err = error_estimate(problem, mem, h, flags[F_FIRST] == 1 or reject)
        if not math.isfinite(err):
            count[C_NEWTON_FAILURES] += 1
            h *= 0.5
            reject, need_lu = True, True
            need_jacobian = not jacobian_fresh
            continue
        fac = min(SAFE, SAFE * (1 + 2 * NIT) / (newt + 2 * NIT))
        quot = max(s[S_FACR], min(s[S_FACL], err ** 0.25 / fac))
        h_new = h / quot
        if err >= 1.0 and not fixed:             # rejected
            count[C_REJECTED] += 1
            if flags[F_FIRST]:
                h *= 0.1
            else:
                h = h_new
            reject, need_lu = True, True
            need_jacobian = not jacobian_fresh
            continue
        # accepted; Gustafsson's predictive controller (IV.8.25)
        if flags[F_ACCEPTED]:
            fac_gus = (s[S_HACC] / h) * (err * err / s[S_ERRACC]) ** 0.25 / SAFE
            quot = max(quot, max(s[S_FACR], min(s[S_FACL], fac_gus)))
            h_new = h / quot
        s[S_HACC], s[S_ERRACC] = h, max(1e-2, err)
        flags[F_ACCEPTED] = 1
        flags[F_FIRST] = 0
        count[C_ACCEPTED] += 1
        accept(mem, h)
        t = s[S_T]
        jacobian_fresh = False
        if reject:
            h_new = min(h_new, h)
        reject, singular = False, 0
        remaining = t_end - t
        quotient = h_new / h
        keep = s[S_THETA] <= s[S_THET] and s[S_QUOT1] <= quotient <= s[S_QUOT2]
        if remaining <= 1e-12 * max(1.0, abs(t_end)):
            s[S_T] = t_end                       # exactly: the caller's clock
            s[S_H] = h if keep else h_new        # the next call starts as the next step would
            for i in range(n):                   # (an accepted step's error is finite, but
                if not math.isfinite(y[i]):      # not every non-finite state shows in it)
                    count[C_STATUS] = STATUS_NON_FINITE
                    return STATUS_NON_FINITE
            return STATUS_OK
        rhs(problem, y, mem.y0)
        count[C_RHS] += 1
        steps_left = remaining / h
        if keep and abs(steps_left - round(steps_left)) <= 1e-9 * steps_left:
            h = remaining / round(steps_left)    # the same h, up to rounding: keep the LU
            continue
        h = fit_to_interval(h_new, remaining, s[S_QUOT1])
        need_lu = True
        need_jacobian = s[S_THETA] > s[S_THET]
