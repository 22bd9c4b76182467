"""`@kernel`: how the functions on the solver's hot path are compiled.

numba counts references to every array it holds (its runtime, NRT): taking an array out of a
NamedTuple such as ModelArrays or Workspace, or slicing one, increments a counter with an atomic
instruction and decrements it again at the end of the scope. docs/design.md §6 lists the rules
that keep these updates out of the force loops; what was left still took most of the time:
under `perf`, 60 % of a residual's samples were in NRT_incref.

A kernel is compiled without the runtime, so none of this is done. The price is that a kernel
must not allocate: no np.empty, no array expression, no slice assigned from another array
(numba copies through a temporary in case they overlap), only loops over arrays its caller
owns. A kernel that does allocate does not compile ("NRT required but not enabled"), so a
mistake cannot pass silently. The arrays a kernel is given keep their own reference counts, so
kernels and ordinary compiled functions call each other freely. Functions declared with
`inline='always'` are compiled as part of their caller, kernel or not.

`_nrt` is an option numba marks as its own (the underscore); numba is pinned
(requirements/lock.txt), and one that dropped the option would refuse it ("Unrecognized
options") at a kernel's first compile, not ignore it.

Compiled as kernels, the thesis AP2's residual (6 segments) takes 1.3 µs instead of 2.4,
its Jacobian 10.5 instead of 16, and a solver step of thesis case 1 43 instead of 63, with
bit-identical flights (scripts/benchmark.py solvers).
"""
from __future__ import annotations

from numba import njit

KERNEL_OPTIONS = dict(cache=True, _nrt=False)


def kernel(function=None, **options):
    """njit(cache=True) without numba's reference counting (see the module's docstring);
    `options` are njit's (nogil=True, say)."""
    if function is None:
        return njit(**KERNEL_OPTIONS, **options)
    return njit(**KERNEL_OPTIONS, **options)(function)
