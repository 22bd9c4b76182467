"""Flight logs (io/flight_log.py) and their frames (validation/frames.py): the shipped AP2 log
reads, its rotation matrices are what its README says, the frames map both ways, and a broken
file is refused in one line naming the file, the line and the column."""
import math
import subprocess

import numpy as np
import pytest

from processes import console_command
from kite_sim_ros.io.flight_log import COLUMNS, read_flight_log
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.model import observables
from kite_sim_ros.validation.reel_out import FC114_LOG, FC114_REEL_OUT_START, reel_out_means
from kite_sim_ros.validation.replay import length_budget
from kite_sim_ros.model.observables import air_velocity_body
from kite_sim_ros.validation.frames import WindFrame, euler_ned, quaternion_wxyz
from kite_sim_ros.sim.initial_state import InitialState, kite_attitude

FLIGHT = FC114_LOG


@pytest.fixture(scope="module")
def log():
    return read_flight_log(FLIGHT)


def test_the_ap2_log_reads_with_orthonormal_attitudes_and_its_own_euler_angles(log):
    assert log.t.shape[0] > 1000 and log.step == pytest.approx(0.02, abs=1e-3)
    rtr = np.einsum("nji,njk->nik", log.ned_from_body, log.ned_from_body)
    assert np.abs(rtr - np.eye(3)).max() < 1e-6                      # rotations, as logged
    assert np.linalg.det(log.ned_from_body).min() > 0.999999
    # body -> NED: the Euler angles of R are the log's roll, pitch and yaw columns
    wrapped = (euler_ned(log.ned_from_body) - log.euler + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(wrapped).max() < 1e-5
    assert log.gaps() == []


def test_the_reel_outs_means_are_the_facts_its_readme_states(log):
    """config/flightdata/README.md, from the original file: in the reel-out (0.8-27.1 s) mean
    tension 1.56 kN at 5.9 m/s, 10.1 kW, airspeed 28.5 m/s, alpha 4.1 deg (to the digits it
    gives); the stroke is the distance gained less the length budget's change (replay.py)."""
    means = reel_out_means(log, start=FC114_REEL_OUT_START)
    assert means["tension_kN"] == pytest.approx(1.56, abs=0.005)
    assert means["reel_speed"] == pytest.approx(5.9, abs=0.05)
    assert means["reel_out_power_kW"] == pytest.approx(10.1, abs=0.05)
    assert means["airspeed"] == pytest.approx(28.5, abs=0.05)
    assert means["alpha_deg"] == pytest.approx(4.1, abs=0.05)
    distance, budget = np.linalg.norm(log.position_ned, axis=1), length_budget(log)
    k = log.index(0.8)
    assert means["stroke_m"] == pytest.approx(distance[-1] - distance[k] - (budget[-1] - budget[k]),
                                              abs=1e-6)


def test_where_the_reel_out_flew_is_the_same_in_the_wind_frame_as_in_ned(log):
    """reel_out_means' elevation and cos β cos φ go through the wind frame (frames.py) and the
    model's wind_window_position; in NED they are the height over the distance and the unit
    position's dot product with the mean horizontal wind's direction. FC114 flew its reel-out
    low in the window: 18-33 deg of elevation, 24.6 on average."""
    means = reel_out_means(log, start=FC114_REEL_OUT_START)
    out = log.t >= FC114_REEL_OUT_START
    position, wind = log.position_ned[out], log.wind_ned[out]
    unit = position / np.linalg.norm(position, axis=1)[:, None]
    downwind = np.append(wind[:, :2].mean(axis=0), 0.0)
    downwind /= np.linalg.norm(downwind)
    assert means["elevation_deg"] == pytest.approx(np.degrees(np.arcsin(-unit[:, 2])).mean(),
                                                   abs=1e-9)
    assert means["wind_cosine"] == pytest.approx((unit @ downwind).mean(), abs=1e-12)
    assert 18.0 < np.degrees(np.arcsin(-unit[:, 2])).min() < 24.0 < means["elevation_deg"] < 25.0
    assert means["wind_speed"] == pytest.approx(np.hypot(wind[:, 0], wind[:, 1]).mean())


def test_a_tether_fitted_at_any_window_start_carries_the_measured_tension(log):
    """InitialState.tether_fit: tension. At FC114's t = 0 the tension is low (702 N) and the
    tether, swept crosswind, bows under its drag to be longer than its chord: the fit once
    stopped at the chord and started 2x too tight, saying nothing."""
    from kite_sim_ros.model.atmosphere import Environment
    from kite_sim_ros.model.tether import TetherParameters
    from kite_sim_ros.sim.simulator import Simulator
    from kite_sim_ros.validation.replay import initial_state
    frame = WindFrame.of_wind(log.wind_ned)
    sim = Simulator("ap2_thesis", environment=Environment(), tether=TetherParameters())
    longer = 0
    for t0 in (0.0, 4.0, 10.0, 12.0, 24.0):
        k = log.index(t0)
        o = sim.reset(initial_state(log, frame, k))
        # the fit's own tolerance is 1e-9 of the length, far inside this
        assert o.tether_force_ground == pytest.approx(log.tether_tension[k], rel=1e-3), t0
        longer += o.tether_length > np.linalg.norm(o.position)
    assert longer >= 2                  # the low tensions' tethers: bowed beyond the chord


def test_the_wind_frame_maps_both_ways_and_points_downwind(log):
    frame = WindFrame.of_wind(log.wind_ned)
    v = np.random.default_rng(1).normal(size=(50, 3))
    assert np.allclose(frame.to_ned(frame.to_world(v)), v, atol=1e-12)
    assert np.linalg.det(frame.from_ned) == pytest.approx(1.0)      # right-handed, as W is
    mean = frame.to_world(log.wind_ned).mean(axis=0)
    assert mean[0] > 10.0 and abs(mean[1]) < 1e-9                  # x_W along the mean wind
    # a wind towards the east: y_W (left of downwind) is north, z_W up
    east = WindFrame(math.pi / 2)
    assert np.allclose(east.to_world([0.0, 1.0, 0.0]), [1.0, 0.0, 0.0], atol=1e-12)
    assert np.allclose(east.to_world([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)
    assert np.allclose(east.to_world([0.0, 0.0, -1.0]), [0.0, 0.0, 1.0], atol=1e-12)
    # heights: the log's -pos_d is the model's z
    assert np.allclose(frame.to_world(log.position_ned)[:, 2], -log.position_ned[:, 2])


def test_an_attitude_goes_into_the_model_and_comes_back_as_the_log_has_it(log):
    frame = WindFrame.of_wind(log.wind_ned)
    for k in (0, 400, 900):
        world = kite_attitude(InitialState(attitude_wxyz=quaternion_wxyz(
            frame.world_from_body(log.ned_from_body[k]))))
        assert np.allclose(frame.ned_from_body(world), log.ned_from_body[k], atol=1e-9)
        # roll and pitch do not depend on the heading of the frame they are taken in
        assert np.allclose(observables.tait_bryan_angles(world)[:2], log.euler[k, :2], atol=1e-6)


def test_the_air_data_of_the_log_are_the_model_s_air_relative_angles(log):
    """u = V cos α cos β, v = V sin β, w = V sin α cos β is the inverse of the model's α, β."""
    body = air_velocity_body(log.airspeed, log.alpha, log.beta)
    for k in range(0, len(log.t), 97):
        world = np.eye(3)
        speed, alpha, beta = observables.air_relative_angles(-body[k], world)
        assert (speed, alpha, beta) == pytest.approx(
            (log.airspeed[k], log.alpha[k], log.beta[k]), abs=1e-9)


def _write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
    return path


@pytest.fixture(scope="module")
def rows():
    lines = FLIGHT.read_text().splitlines()
    return lines[0].split(","), [line.split(",") for line in lines[1:40]]


@pytest.mark.parametrize("case, field, line", [
    ("missing column", "tether_speed", 1), ("nan", "alpha", 5), ("text", "pos_e", 7),
    ("backwards", "t", 12), ("short row", "tether_tension", 9)])
def test_a_broken_log_is_refused_naming_the_file_the_line_and_the_column(tmp_path, rows, case,
                                                                         field, line):
    header, data = rows[0][:], [r[:] for r in rows[1]]
    if case == "missing column":
        i = header.index("tether_speed")
        header.pop(i)
        data = [r[:i] + r[i + 1:] for r in data]
    elif case == "nan":
        data[3][header.index("alpha")] = "nan"
    elif case == "text":
        data[5][header.index("pos_e")] = "north"
    elif case == "backwards":
        data[10][0] = data[5][0]
    else:
        data[7] = data[7][:header.index("tether_tension")]
    path = _write(tmp_path / "bad.csv", header, data)
    with pytest.raises(ConfigError) as e:
        read_flight_log(path)
    assert (e.value.path, e.value.field, e.value.line) == (str(path), field, line)
    done = subprocess.run(console_command("kite_validate", "kite_sim_ros.cli.validate")
                          + [str(path)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip() == f"kite_validate: {path}:{line}: {field}: " \
        + str(e.value).split(f"{field}: ", 1)[1]


def test_windows_that_span_a_gap_are_skipped_and_counted(tmp_path, rows):
    from kite_sim_ros.validation.replay import ReplaySettings, window_starts
    header, data = rows
    kept = data[:10] + data[25:]                     # 0.3 s missing after 0.18 s
    log = read_flight_log(_write(tmp_path / "gap.csv", header, kept))
    assert log.gaps() == [(pytest.approx(float(data[9][0])), pytest.approx(float(data[25][0])))]
    starts, skipped = window_starts(log, ReplaySettings(horizons=(0.1,), every=0.1))
    assert skipped >= 1
    for k in starts:
        assert not (log.t[k] < log.gaps()[0][1] and log.t[k] + 0.1 > log.gaps()[0][0])
    assert COLUMNS[0] == "t"


def test_the_log_s_deflection_signs_are_the_model_s_both_ways(log, tmp_path):
    """+aileron rolls left, +elevator pitches the nose down, +rudder yaws the nose left: in the
    AP2's log (so its deflections go into the model unchanged) and in a log of the model's own
    flight, whose signs are docs/model.md §1's by construction (the regression recovers them
    once the surfaces are excited apart from the autopilot's answers)."""
    from kite_sim_ros.io.flight_log import write_flight_log
    from kite_sim_ros.io.kite_files import load_kite
    from kite_sim_ros.sim.scenario import load_scenario
    from kite_sim_ros.validation.signs import kite_deflection_signs
    from kite_sim_ros.validation.synthetic import simulated_log
    kite = load_kite("ap2_thesis")
    measured = kite_deflection_signs(log, kite)
    for surface, fit in measured.items():
        # significant at 3 sigma with the autocorrelation-corrected t
        assert fit.coefficient < 0.0 and fit.t < -3.0, (surface, fit)
    write_flight_log(tmp_path / "model.csv", simulated_log(load_scenario("case3_reelout"), 6.0,
                                                            excitation_deg=2.0))
    simulated = kite_deflection_signs(read_flight_log(tmp_path / "model.csv"), kite)
    for surface, fit in simulated.items():
        assert fit.coefficient < 0.0 and fit.t < -2.0, (surface, fit)
