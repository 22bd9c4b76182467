"""Helper process for test_recorder: flies case 1 and records it, printing progress lines
'wall sim' until it is killed (or stopped by SIGTERM)."""
import sys
import time

from kite_sim_ros.io.recorder import BagRecorder
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.sim.simulator import Simulator
from kite_sim_ros.sim.solvers import SolverSettings

sim = Simulator("ap2_thesis", environment=Environment(v_ref=35.0),
                solver=SolverSettings(name="radau5ode"))
recorder = BagRecorder(sys.argv[1], flush_seconds=float(sys.argv[2]), handle_signals=True)
recorder.write_observation(sim.observation)
while not recorder.stop_requested:
    o = sim.step(0.02)
    recorder.write_observation(o)
    print(f"{time.monotonic():.6f} {o.time:.6f}", flush=True)
recorder.close()
sys.exit(128 + recorder.stop_requested)
