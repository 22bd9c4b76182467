import os
import tempfile

# numba's cache must be writable even when pytest is run directly rather than through make.
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "kite_sim_numba"))
os.environ.setdefault("KITE_SIM_CACHE", os.path.join(tempfile.gettempdir(), "kite_sim_cache"))
