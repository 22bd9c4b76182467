"""Full-envelope aerodynamic tables of one surface (docs/model.md §3, thesis eq 5.5-5.12).

A table is C_L, C_D, C_M at N equally spaced angles over [-180°, 180°] (both ends, the same
physical angle, hold the same values). The 3D polar (lifting line or XFLR5) is used between its
stall points; beyond the polar's range (its end + 5°) Kirke's post-stall correlation with the
finite-AR factors; a shape-preserving cubic interpolating spline through the joined points
bridges the gaps: from stall to Kirke, and across ±180°.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator

from .kernel import kernel

TABLE_SIZE = 1024          # samples over [-180°, 180°] (thesis §5.2.3)
POST_STALL_GAP_DEG = 5.0   # Kirke starts 5° beyond the end of the 3D polar
POST_STALL_STEP_DEG = 1.0
WRAP_GAP_DEG = 5.0         # the spline bridges 175°..180°..-175° to close the table periodically


@dataclass(frozen=True)
class AeroTable:
    """C_L, C_D, C_M sampled at `alpha_deg` (uniform over [-180, 180], both ends included)."""
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray

    def coefficients(self) -> np.ndarray:
        """(N, 3) array [cl, cd, cm], the layout the compiled lookup takes."""
        return np.ascontiguousarray(np.column_stack([self.cl, self.cd, self.cm]))


def kirke_2d(alpha_deg, camber_pct):
    """Kirke's 2D post-stall C_l, C_d, C_m (eq 5.5-5.7); negative α by mirroring the section.

    Mirroring a section about its chord turns (α, ξ) into (-α, -ξ): C_l and C_m change sign and
    the camber's effect on the peak drag reverses. The constant camber drag 0.05 ξ is taken
    with |ξ|: with -ξ (the literal mirror) C_d is negative for 158° < |α| < 180° at 4 % camber,
    a thrust no section produces.
    """
    alpha = np.radians(np.abs(alpha_deg))
    sign = np.where(np.asarray(alpha_deg) < 0.0, -1.0, 1.0)
    xi = sign * camber_pct
    s = np.sin(alpha)
    cl = sign * (1.0 + 0.05 * xi) * np.sin(2.0 * alpha)
    cd = (0.9 + 0.025 * xi) * (1.5 * s**3 + 0.5 * s + 0.05 * abs(camber_pct))
    cm = -sign * 0.25 * cd
    return cl, cd, cm


def finite_aspect_ratio_factors(aspect_ratio: float):
    """Kirke's finite-AR factors κ_l and κ_d (eq 5.8, 5.9)."""
    ar = aspect_ratio
    return -0.0018 * ar**2 + 0.0564 * ar + 0.3965, -0.001 * ar**2 + 0.036 * ar + 0.4548


def post_stall_coefficients(alpha_deg, camber_pct: float, aspect_ratio: float):
    """3D post-stall C_L = κ_l C_l, C_D = κ_d C_d, C_M = κ_d C_m (eq 5.10-5.12)."""
    kappa_l, kappa_d = finite_aspect_ratio_factors(aspect_ratio)
    cl, cd, cm = kirke_2d(alpha_deg, camber_pct)
    return kappa_l * cl, kappa_d * cd, kappa_d * cm


def post_stall_knots(alpha_min: float, alpha_max: float):
    """The Kirke angles of the join (1° steps from 5° beyond the polar to 5° short of ±180°)."""
    end = 180.0 - WRAP_GAP_DEG
    positive = np.arange(alpha_max + POST_STALL_GAP_DEG, end + 1e-9, POST_STALL_STEP_DEG)
    negative = -np.arange(-alpha_min + POST_STALL_GAP_DEG, end + 1e-9, POST_STALL_STEP_DEG)[::-1]
    return negative, positive


def attached_flow_points(cl) -> slice:
    """The points of a 3D polar from its C_L minimum to its C_L maximum (its two stall points).

    Beyond them a lifting line has no unique solution: with the sections' lift falling, the
    circulation can stall in cells, and the solution depends on the number of strips (AP2 wing
    at 17°: C_L 1.46 / 1.43 / 1.25 with 8 / 12 / 16 strips) and can collapse within a degree
    (1.32 -> 1.17 from 19° to 20° with 8), steeper than the table's samples may step.
    """
    cl = np.asarray(cl, float)
    low, high = int(np.argmin(cl)), int(np.argmax(cl))
    if high - low < 2:
        raise ValueError("the polar has no attached-flow range (its C_L maximum is not above "
                         "its minimum at a larger angle)")
    return slice(low, high + 1)


def full_envelope_table(alpha_deg, cl, cd, cm, camber_pct: float, aspect_ratio: float,
                        size: int = TABLE_SIZE) -> AeroTable:
    """Join a 3D polar with Kirke's post-stall model and sample it over [-180°, 180°] (§5.2.3).

    The polar's points between its stall points are kept; Kirke's correlation starts 5° beyond
    the polar's range, as in the thesis (its polars ended at ±25°, Kirke from ±30°). Where the
    formula holds on its own (beyond a knot of the join) the samples are its values; elsewhere a
    PCHIP (monotone piecewise cubic, Fritsch-Carlson) through all joined points. A C² cubic
    spline would overshoot across the stall-to-Kirke bridge (the AP2 fin's C_L would rise 1 %
    above its C_Lmax past stall); PCHIP makes no new extremum and keeps the table continuous,
    across ±180° too, where the two branches of the correlation meet.
    """
    alpha_deg = np.asarray(alpha_deg, float)
    negative, positive = post_stall_knots(alpha_deg[0], alpha_deg[-1])
    attached = attached_flow_points(cl)
    knots = np.concatenate([negative, alpha_deg[attached], positive])
    values = [np.concatenate([post_stall_coefficients(negative, camber_pct, aspect_ratio)[k],
                              np.asarray(c, float)[attached],
                              post_stall_coefficients(positive, camber_pct, aspect_ratio)[k]])
              for k, c in enumerate((cl, cd, cm))]
    # Close the circle: one knot at -180° (= +180°) at the mean of the two branches' limits.
    wrap = [0.5 * (a + b) for a, b in zip(post_stall_coefficients(180.0, camber_pct, aspect_ratio),
                                          post_stall_coefficients(-180.0, camber_pct, aspect_ratio))]
    knots = np.concatenate([[-180.0], knots, [180.0]])
    samples = np.linspace(-180.0, 180.0, size)
    formula = post_stall_coefficients(samples, camber_pct, aspect_ratio)
    in_formula = ((samples >= negative[0]) & (samples <= negative[-1])) | \
                 ((samples >= positive[0]) & (samples <= positive[-1]))
    out = []
    for k in range(3):
        spline = PchipInterpolator(knots, np.concatenate([[wrap[k]], values[k], [wrap[k]]]))
        column = np.where(in_formula, formula[k], spline(samples))
        column[[0, -1]] = wrap[k]        # the same angle: the knot's value, without rounding
        out.append(column)
    return AeroTable(samples, *out)


@njit(cache=True, inline='always')
def wrap_angle(alpha):
    """An angle in rad wrapped into [-π, π)."""
    return (alpha + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, inline='always')
def aero_lookup(coefficients, alpha):
    """C_L, C_D, C_M at α (rad, any value) by O(1) linear interpolation in a uniform table (§5.2.3)."""
    n = coefficients.shape[0]
    x = (wrap_angle(alpha) + math.pi) / (2.0 * math.pi) * (n - 1)
    i = min(int(x), n - 2)
    w = x - i
    return ((1.0 - w) * coefficients[i, 0] + w * coefficients[i + 1, 0],
            (1.0 - w) * coefficients[i, 1] + w * coefficients[i + 1, 1],
            (1.0 - w) * coefficients[i, 2] + w * coefficients[i + 1, 2])


@kernel
def aero_lookup_slopes(coefficients, alpha):
    """dC_L/dα, dC_D/dα, dC_M/dα (per rad) of aero_lookup's interpolation at α: the slopes of
    the table's interval holding α (for the analytic Jacobian)."""
    n = coefficients.shape[0]
    x = (wrap_angle(alpha) + math.pi) / (2.0 * math.pi) * (n - 1)
    i = min(int(x), n - 2)
    scale = (n - 1) / (2.0 * math.pi)
    return ((coefficients[i + 1, 0] - coefficients[i, 0]) * scale,
            (coefficients[i + 1, 1] - coefficients[i, 1]) * scale,
            (coefficients[i + 1, 2] - coefficients[i, 2]) * scale)


def table_summary(table: AeroTable) -> dict:
    """Characteristic numbers of a table: lift slope (-2°..4°, per rad), zero-lift angle, C_Lmax
    and its angle, minimum C_D and best L/D (all three within ±40°), C_D at 90° (angles in deg)."""
    a = table.alpha_deg
    cl_at = lambda x: float(np.interp(x, a, table.cl))  # noqa: E731
    slope = (cl_at(4.0) - cl_at(-2.0)) / math.radians(6.0)
    attached = (a > 0.0) & (a < 40.0)
    i_max = int(np.flatnonzero(attached)[np.argmax(table.cl[attached])])
    near = np.abs(a) < 40.0
    summary = {
        "lift_slope_per_rad": slope,
        "zero_lift_angle_deg": -math.degrees(cl_at(0.0) / slope),
        "cl_max": float(table.cl[i_max]),
        "stall_angle_deg": float(a[i_max]),
        "cd_min": float(table.cd[near].min()),
        "cd_90": float(np.interp(90.0, a, table.cd)),
        "max_lift_to_drag": float((table.cl[near] / table.cd[near]).max()),
    }
    return {k: round(v, 9) + 0.0 for k, v in summary.items()}   # + 0.0: no "-0.0" for symmetric tails
