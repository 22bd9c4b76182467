"""Observables (docs/model.md §1): the compiled attitude functions agree with scipy's Rotation and
with rigid-body kinematics."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kite_sim_ros.model.observables import (WORLD_FROM_NED, body_rates, orthonormal_body_frame,
                                            quaternion_wxyz, tait_bryan_angles)

ROTATIONS = Rotation.random(200, random_state=3)
# the kite's particles in body axes: nose m1, wing tips m2 (right) and m3, tail m4, fin top m5
BODY = np.array([[0.0, 0, 0], [1.0, 0, 0], [0.1, 2.7, 0], [0.1, -2.7, 0], [-1.6, 0, 0],
                 [-1.7, 0, -0.6]])


def test_quaternion_is_scipys_with_w_positive():
    for r in ROTATIONS:
        x, y, z, w = r.as_quat()
        want = np.array([w, x, y, z]) * (1.0 if w >= 0 else -1.0)
        np.testing.assert_allclose(quaternion_wxyz(r.as_matrix()), want, atol=1e-12)
    # half turns, where the trace is -1 and a trace-only formula divides by zero
    for axis in np.eye(3):
        q = quaternion_wxyz(Rotation.from_rotvec(np.pi * axis).as_matrix())
        assert q[0] == pytest.approx(0.0, abs=1e-12) and np.abs(q[1:]) @ axis == pytest.approx(1.0)


def test_tait_bryan_angles_are_scipys_zyx_of_ned_from_frd():
    for r in ROTATIONS:
        attitude = WORLD_FROM_NED @ r.as_matrix()        # a kite whose NED attitude is r
        yaw, pitch, roll = r.as_euler("ZYX")
        np.testing.assert_allclose(tait_bryan_angles(attitude), [roll, pitch, yaw], atol=1e-9)


def test_frame_and_rates_of_a_rigid_body_turning_at_a_known_rate():
    rng = np.random.default_rng(5)
    for r in ROTATIONS[:50]:
        attitude, origin = r.as_matrix(), rng.normal(size=3) * 100
        positions = origin + BODY @ attitude.T
        np.testing.assert_allclose(orthonormal_body_frame(positions), attitude, atol=1e-12)
        omega_body = rng.normal(size=3)
        velocities = rng.normal(size=3) + np.cross(attitude @ omega_body, positions - origin)
        np.testing.assert_allclose(body_rates(positions, velocities, attitude), omega_body, atol=1e-12)


def test_a_kite_facing_exactly_upwind_has_a_yaw_of_plus_pi_and_no_roll():
    # the launch's attitude: nose to -x_W, right wing to +y_W (FRD y to starboard), belly down;
    # its exact zeros must not turn into -0.0 and flip ψ and φ to -π
    upwind = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
    roll, pitch, yaw = tait_bryan_angles(upwind)
    assert (roll, pitch, yaw) == (0.0, 0.0, np.pi)
    # world-from-body: a half turn about y_W
    np.testing.assert_array_equal(quaternion_wxyz(upwind), [0.0, 0.0, 1.0, 0.0])


def test_the_quasi_steady_force_is_loyds_at_a_third_of_the_wind_and_nothing_reeling_in():
    import math
    from kite_sim_ros.model.observables import quasi_steady_tether_force
    rho, v_w, area, cl, cd = 1.2, 10.0, 3.0, 0.9, 0.09     # E = 10
    still = quasi_steady_tether_force(rho, v_w, area, cl, cd, 0.0, 0.0, 0.0)
    assert still == pytest.approx(0.5 * rho * v_w**2 * area * math.hypot(cl, cd) * 101.0)
    # Loyd's optimum reels out at a third of the wind along the tether: (1 - 1/3)² of the force
    elevation = math.radians(30.0)
    third = math.cos(elevation) / 3.0 * v_w
    assert quasi_steady_tether_force(rho, v_w, area, cl, cd, elevation, 0.0, third) == \
        pytest.approx(still * (math.cos(elevation) * 2.0 / 3.0) ** 2)
    # the same at ±azimuth (symmetry); reeling in adds to the wind along the tether; none
    # where the reel-out takes all of it, none without wind
    assert quasi_steady_tether_force(rho, v_w, area, cl, cd, elevation, 0.4, third) == \
        quasi_steady_tether_force(rho, v_w, area, cl, cd, elevation, -0.4, third)
    assert quasi_steady_tether_force(rho, v_w, area, cl, cd, elevation, 0.0, -4.0) == \
        pytest.approx(still * (math.cos(elevation) + 0.4) ** 2)
    assert quasi_steady_tether_force(rho, v_w, area, cl, cd, elevation, 0.0, 3 * third) == 0.0
    assert quasi_steady_tether_force(rho, 0.0, area, cl, cd, 0.0, 0.0, 0.0) == 0.0
