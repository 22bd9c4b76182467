"""LU factorisation with partial pivoting and its solve, in place, for the real and complex
iteration matrices of the velocity block, skipping what is zero by the model's structure.

The block is tens to hundreds of unknowns: the tether's particles in a chain (each couples to
its neighbours, a band of 3×3 blocks), the kite's six particles (a dense block: the links and
the aerodynamics couple them all), and the winch's reel-out speed last (the segments' rest
length moves with it, so its column is full down the tether). Every other entry is an exact
zero, and a dense LU spends most of its time subtracting multiples of them: at 48 segments its
cost grows as n³ while the band's grows as n.

So the matrix is described by its profile, an int array (3, n), and the last row and column
(the border) are kept dense:
- first[i] = profile[FIRST, i], right[i] = profile[RIGHT, i]: row i's first column and its last
  column before the border with anything non-zero (the diagonal included);
- lower[k] = profile[LOWER, k]: the last row before the border that may be non-zero in column k,
  max{i : first[i] ≤ k}, which rises with k.

Gaussian elimination with partial pivoting keeps the fill inside this envelope (the banded LU's
argument: step k takes its pivot from rows k..lower[k] or the border, and a row it updates gets
fill only up to the pivot row's right). A row swap carries first and right with the rows, and
an update of row i by the pivot row k widens right[i] to right[k]. This holds unless the border
row is the pivot; the factorisation then goes on as a dense one (every profile full). Each
skipped operation is a subtraction of an exact zero, so the factors, the pivots and the
solutions are those of the dense LU (LAPACK's getrf order), bit for bit; `test_profile_lu.py`
checks this.

A hand loop in numba beats a call into LAPACK at this size, and it allocates nothing.
"""
from __future__ import annotations

from numba import njit

from ..model.kernel import kernel

FIRST, RIGHT, LOWER = range(3)       # the rows of a profile


@kernel
def find_profile(jx, jv, profile):
    """The profile (3, n) of λ I - jv - c jx, whatever λ and c ≠ 0."""
    n = jx.shape[0]
    border = n - 1
    for i in range(border):
        first = i
        for j in range(i):
            if jx[i, j] != 0.0 or jv[i, j] != 0.0:
                first = j
                break
        right = i
        for j in range(border - 1, i, -1):
            if jx[i, j] != 0.0 or jv[i, j] != 0.0:
                right = j
                break
        profile[FIRST, i], profile[RIGHT, i] = first, right
    for k in range(border):
        profile[LOWER, k] = k
    for i in range(border):
        k = profile[FIRST, i]
        if i > profile[LOWER, k]:
            profile[LOWER, k] = i
    for k in range(1, border):
        if profile[LOWER, k - 1] > profile[LOWER, k]:
            profile[LOWER, k] = profile[LOWER, k - 1]
    profile[FIRST, border], profile[RIGHT, border], profile[LOWER, border] = 0, border, border


@njit(cache=True, inline='always')
def row_dot(a, profile, i, x, acc):
    """acc + Σ_j a[i, j] x[j] over row i's profile (a of that profile, or within it), in the
    order of the dense sum."""
    border = a.shape[1] - 1
    right = profile[RIGHT, i]
    for j in range(profile[FIRST, i], right + 1):
        acc += a[i, j] * x[j]
    if right < border:
        acc += a[i, border] * x[border]
    return acc


@kernel
def _go_dense(k, profile):
    """Every profile from step k on full: the dense LU's operations."""
    border = profile.shape[1] - 1
    for i in range(border + 1):
        profile[FIRST, i], profile[RIGHT, i] = 0, max(border - 1, i)
    for j in range(k, border):
        profile[LOWER, j] = border - 1


@kernel
def lu_factor(a, pivots, profile):
    """P A = L U in place (unit lower L below the diagonal, as LAPACK's getrf) within a's
    profile (find_profile's), which becomes the factors' own; False if a pivot is exactly zero."""
    n = a.shape[0]
    border = n - 1
    for k in range(n):
        p, big = k, abs(a[k, k])
        if k < border:
            for i in range(k + 1, profile[LOWER, k] + 1):
                if abs(a[i, k]) > big:
                    p, big = i, abs(a[i, k])
            if abs(a[border, k]) > big:
                p, big = border, abs(a[border, k])
                _go_dense(k, profile)
        pivots[k] = p
        if big == 0.0:
            return False
        if p != k:
            first = min(profile[FIRST, k], profile[FIRST, p])
            right = max(profile[RIGHT, k], profile[RIGHT, p])
            for j in range(first, right + 1):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            if right < border:
                a[k, border], a[p, border] = a[p, border], a[k, border]
            profile[FIRST, k], profile[FIRST, p] = profile[FIRST, p], profile[FIRST, k]
            profile[RIGHT, k], profile[RIGHT, p] = profile[RIGHT, p], profile[RIGHT, k]
        if k == border:
            break
        inverse = 1.0 / a[k, k]
        right = profile[RIGHT, k]
        last_row = profile[LOWER, k]
        i = k + 1 if k < last_row else border      # rows k+1..profile[LOWER, k], then the border
        while i <= border:
            factor = a[i, k] * inverse
            a[i, k] = factor
            if factor != 0.0:
                for j in range(k + 1, right + 1):
                    a[i, j] -= factor * a[k, j]
                if right < border:
                    a[i, border] -= factor * a[k, border]
                if right > profile[RIGHT, i]:
                    profile[RIGHT, i] = right
            i = border if i == last_row else i + 1
    return True


@kernel
def lu_solve(lu, pivots, profile, b):
    """Solve A x = b in place with the factors and the profile of lu_factor."""
    n = lu.shape[0]
    border = n - 1
    for k in range(n):
        p = pivots[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(profile[FIRST, i], i):
            s -= lu[i, j] * b[j]
        b[i] = s
    b[border] /= lu[border, border]
    for i in range(border - 1, -1, -1):
        s = b[i]
        right = profile[RIGHT, i]
        for j in range(i + 1, right + 1):
            s -= lu[i, j] * b[j]
        if right < border:
            s -= lu[i, border] * b[border]
        b[i] = s / lu[i, i]
