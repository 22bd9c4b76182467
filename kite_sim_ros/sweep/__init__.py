"""Sweeps of a scenario over its settings (kite_sweep): the grid, a run, the results, Dask."""
