"""Compiled functions called from Python once per step without numba's dispatch.

A call through a numba dispatcher first types its arguments to pick the compiled version: for
the solver's and the observation's arguments, tuples of ~50 arrays, that costs 9 µs of a
0.08 ms step (scripts/benchmark.py solvers). The compiled version's own entry still converts the
arguments, but skips the typing; it is looked up once for arguments whose types never change
(a Simulator's model, workspace and solver memory keep theirs for its life).
"""
from __future__ import annotations

from numba import typeof


class CompiledCall:
    """`dispatcher` called through numba the first time (which compiles or loads it), then
    through the entry compiled for those arguments' types; reset() when they may change."""

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self.reset()

    def reset(self) -> None:
        self.call = self._first

    def _first(self, *args):
        result = self.dispatcher(*args)
        self.call = compiled_entry(self.dispatcher, *args)
        return result

    def __call__(self, *args):
        return self.call(*args)


def compiled_entry(dispatcher, *args):
    """The entry of `dispatcher`'s version compiled for the types of `args`, or the dispatcher
    itself when there is none yet (call it once through the dispatcher first)."""
    compiled = dispatcher.overloads.get(tuple(typeof(a) for a in args))
    return compiled.entry_point if compiled is not None else dispatcher
