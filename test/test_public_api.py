"""The package's public face: the names a Python user needs, each the one object of its module,
and a flight through them alone."""
import subprocess
import sys

import numpy as np
import pytest

import kite_sim_ros


@pytest.mark.parametrize("name", kite_sim_ros.__all__)
def test_each_exported_name_is_the_defining_modules_object(name):
    import importlib
    module = importlib.import_module(f"kite_sim_ros.{kite_sim_ros._EXPORTS[name]}")
    assert getattr(kite_sim_ros, name) is getattr(module, name)


def test_importing_the_package_loads_no_numerics():
    code = "import sys, kite_sim_ros; print(sorted({'numba', 'numpy', 'scipy', 'rclpy'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_a_flight_through_the_public_names(tmp_path):
    from kite_sim_ros import BagRecorder, Environment, InitialState, Inputs, Simulator, read_flight
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=8.9),
                    initial=InitialState(elevation_deg=60))
    with BagRecorder(tmp_path / "flight", topics=["odom"]) as bag:
        bag.write_observation(sim.observation)
        for _ in range(50):
            bag.write_observation(sim.step(0.02, Inputs(elevator=-0.03, winch_speed=1.0)))
    t, position = read_flight(tmp_path / "flight")["position"]
    assert len(t) == 51 and np.allclose(position[-1], sim.observation.position)
