"""A flight log's frames and this model's (docs/validation.md, Frames).

The log: positions, velocities and the wind in NED (north, east, down) relative to the ground
station; the attitude as the body (FRD) -> NED rotation. The model: the wind frame W (x_W
downwind, y_W to the left, z_W up; docs/design.md §2) and the same FRD body. W is fixed per file:
x_W along the file's mean horizontal wind (the direction it blows towards), so a replay window
and the whole file share one frame, and the wind's turning within the file shows as a y_W
component, not as a frame that turns under the kite.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..model.observables import WORLD_FROM_NED, tait_bryan_angles


@dataclass(frozen=True)
class WindFrame:
    """W in NED: x_W horizontal at `heading` (rad, from north towards east, where the wind
    blows to), z_W up, y_W = z_W × x_W (to the left of x_W)."""
    heading: float

    @classmethod
    def of_wind(cls, wind_ned: np.ndarray) -> "WindFrame":
        """The frame of the mean horizontal wind of (n, 3) NED wind samples."""
        mean = np.mean(np.asarray(wind_ned, float)[:, :2], axis=0)
        if np.hypot(*mean) == 0.0:
            raise ValueError("no mean horizontal wind: the wind frame is undefined")
        return cls(math.atan2(mean[1], mean[0]))

    @property
    def from_ned(self) -> np.ndarray:
        """(3, 3) rows x_W, y_W, z_W in NED: v_W = from_ned @ v_NED."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])

    def to_world(self, v_ned: np.ndarray) -> np.ndarray:
        """NED vectors (..., 3) in W."""
        return np.asarray(v_ned, float) @ self.from_ned.T

    def to_ned(self, v_world: np.ndarray) -> np.ndarray:
        """W vectors (..., 3) in NED."""
        return np.asarray(v_world, float) @ self.from_ned

    def world_from_body(self, ned_from_body: np.ndarray) -> np.ndarray:
        """FRD -> W rotations (..., 3, 3) of FRD -> NED ones."""
        return self.from_ned @ np.asarray(ned_from_body, float)

    def ned_from_body(self, world_from_body: np.ndarray) -> np.ndarray:
        return self.from_ned.T @ np.asarray(world_from_body, float)


def quaternion_wxyz(rotation: np.ndarray) -> tuple:
    """(w, x, y, z) of a rotation matrix (InitialState.attitude_wxyz's order)."""
    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    return float(w), float(x), float(y), float(z)


def euler_ned(ned_from_body: np.ndarray) -> np.ndarray:
    """roll, pitch, yaw (ZYX) of FRD -> NED rotations (..., 3, 3), rad, as the logs have them
    (the model's own Tait-Bryan angles, taken in the log's NED instead of W's)."""
    rotations = np.asarray(ned_from_body, float)
    flat = [tait_bryan_angles(WORLD_FROM_NED @ r) for r in rotations.reshape(-1, 3, 3)]
    return np.array(flat).reshape(rotations.shape[:-2] + (3,))


