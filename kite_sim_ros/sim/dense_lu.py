"""Dense LU factorisation with partial pivoting and its solve, in place, for real or complex
matrices of the size of the velocity block (tens of unknowns): a hand loop in numba beats a
call into LAPACK at this size and allocates nothing."""
from __future__ import annotations

from ..model.kernel import kernel


@kernel
def lu_factor(a, pivots):
    """P A = L U in place (unit lower L below the diagonal, as LAPACK's getrf); False if a pivot
    is exactly zero."""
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


@kernel
def lu_solve(lu, pivots, b):
    """Solve A x = b in place with the factors of lu_factor."""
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
