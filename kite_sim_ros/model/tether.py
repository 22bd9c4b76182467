"""The reeling particle tether and the spring-dampers it shares with the kite (docs/model.md §5,
thesis eq 5.23-5.28). Scalar and 3-vector functions, numba-compiled, allocation-free."""
from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from .fields import Checked, setting
from .kernel import kernel


@dataclass(frozen=True)
class TetherParameters(Checked):
    """The tether: KiteSim's defaults (Fechner et al. 2015; the thesis prints none), and its
    length at the start."""
    segments: int = setting(6, "number of segments n", ge=1, le=64)
    length: float = setting(150.0, "length at the start (unstretched), m", gt=0.0)
    # the thickest AWE tethers are a few centimetres (a 1 m one weighs 570 kg per metre)
    diameter: float = setting(0.004, "diameter d_t, m", gt=0.0, le=0.1)
    density: float = setting(724.0, "material density ρ_t, kg/m³", gt=0.0)
    drag_coefficient: float = setting(0.958, "drag coefficient C_D,t across the tether", ge=0.0)
    unit_stiffness: float = setting(614600.0, "c_spring = k_s l_s, N (EA)", gt=0.0)
    unit_damping: float = setting(473.0, "k_d l_s, N s", ge=0.0)


@njit(cache=True, inline='always')
def tether_segment_length(tether_length, segments):
    """l_s = l_t / n (§5.5)."""
    return tether_length / segments


@njit(cache=True, inline='always')
def tether_particle_mass(segment_length, diameter, density):
    """m_tp = l_s rho_t π (d_t/2)² of an inner particle; the end particles carry half (§5.5)."""
    return segment_length * density * math.pi * 0.25 * diameter * diameter


@njit(cache=True, inline='always')
def tether_segment_stiffness(segment_length, unit_stiffness, unit_damping):
    """k_s = c_spring / l_s and k_d = damping / l_s: a longer segment is softer (§5.5)."""
    return unit_stiffness / segment_length, unit_damping / segment_length


@njit(cache=True, inline='always')
def spring_damper_force(p_i, p_j, v_i, v_j, rest_length, k_s, k_d, out):
    """Force on particle j of the spring-damper from i to j (eq 5.23), written into `out`;
    particle i receives -out. With s = p_i - p_j: F = (k_s (|s| - l) + k_d ŝ·(v_i - v_j)) ŝ,
    the same in tension and compression (the kite's links, §5.1.2)."""
    sx, sy, sz = p_i[0] - p_j[0], p_i[1] - p_j[1], p_i[2] - p_j[2]
    length = math.sqrt(sx * sx + sy * sy + sz * sz)
    ux, uy, uz = sx / length, sy / length, sz / length
    rate = ux * (v_i[0] - v_j[0]) + uy * (v_i[1] - v_j[1]) + uz * (v_i[2] - v_j[2])
    magnitude = k_s * (length - rest_length) + k_d * rate
    out[0], out[1], out[2] = magnitude * ux, magnitude * uy, magnitude * uz


# A rope's tension switches off when it goes slack: a kink that the implicit solver can only
# cross in tiny steps (a slack tether particle bounces off the taut state some 100 times a
# second, and 500 steps did not get a 20 ms step past it). So the switch is smoothed over a
# force scale F_ε: the tension is F_ε softplus(T_raw / F_ε) of the linear law T_raw, which
# differs from max(0, T_raw) by at most F_ε ln 2 (at T_raw = 0) and is never negative.
ROPE_SMOOTHING = 5.0        # N


@kernel
def softplus(x):
    """ln(1 + e^x), without overflow."""
    return x + math.log1p(math.exp(-x)) if x > 0.0 else math.log1p(math.exp(x))


@kernel
def logistic(x):
    """1 / (1 + e^-x), the derivative of softplus, without overflow."""
    if x >= 0.0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


@kernel
def rope_tension(spring, damper):
    """The rope's tension (ROPE_SMOOTHING): T_raw = S + D w(S / F_ε), with S = k_s (|s| - l) the
    spring's part, D = k_d ŝ·ṡ the damper's, and w = logistic, so that a slack rope (S < 0)
    has no damping either; then T = F_ε softplus(T_raw / F_ε). Returns (T, ∂T/∂S, ∂T/∂D)."""
    f = ROPE_SMOOTHING
    weight = logistic(spring / f)
    raw = spring + damper * weight
    blend = logistic(raw / f)
    return f * softplus(raw / f), blend * (1.0 + damper * weight * (1.0 - weight) / f), blend * weight


@njit(cache=True, inline='always')
def tether_segment_force(p_i, p_j, v_i, v_j, rest_length, k_s, k_d, out):
    """Force on particle j of the tether segment from i to j (eq 5.23 for a rope), into `out`;
    particle i receives -out. A rope only pulls: the tension of the linear law
    k_s (|s| - l) + k_d ŝ·(v_i - v_j) where it is taut and pulling, nothing where it is slack,
    not even its damping, the switch smoothed (rope_tension). Returns the tension. (The thesis'
    KiteSim kept 0.1 k_s in compression: a slack tether pushed its ends apart, by 262 N in a
    sagging reel-out.)"""
    sx, sy, sz = p_i[0] - p_j[0], p_i[1] - p_j[1], p_i[2] - p_j[2]
    length = math.sqrt(sx * sx + sy * sy + sz * sz)
    rate = (sx * (v_i[0] - v_j[0]) + sy * (v_i[1] - v_j[1]) + sz * (v_i[2] - v_j[2])) / length
    tension, _, _ = rope_tension(k_s * (length - rest_length), k_d * rate)
    scale = tension / length
    out[0], out[1], out[2] = scale * sx, scale * sy, scale * sz
    return tension


@njit(cache=True, inline='always')
def tether_segment_drag(p_i, p_j, v_i, v_j, wind_mid, rho, diameter, drag_coefficient, out):
    """Drag of one segment at its midpoint (eq 5.26-5.28), written into `out`; half of it acts
    on each end particle. Only the apparent wind perpendicular to the segment counts:
    F = ½ rho |v_a⊥|² |s| d_t C_D,t unit(v_a⊥)."""
    sx, sy, sz = p_j[0] - p_i[0], p_j[1] - p_i[1], p_j[2] - p_i[2]
    length = math.sqrt(sx * sx + sy * sy + sz * sz)
    ux, uy, uz = sx / length, sy / length, sz / length
    ax = wind_mid[0] - 0.5 * (v_i[0] + v_j[0])
    ay = wind_mid[1] - 0.5 * (v_i[1] + v_j[1])
    az = wind_mid[2] - 0.5 * (v_i[2] + v_j[2])
    along = ax * ux + ay * uy + az * uz
    px, py, pz = ax - along * ux, ay - along * uy, az - along * uz
    speed = math.sqrt(px * px + py * py + pz * pz)
    # ½ rho |v⊥|² A unit(v⊥) = ½ rho |v⊥| A v⊥ : no division, so finite at v⊥ = 0
    scale = 0.5 * rho * speed * length * diameter * drag_coefficient
    out[0], out[1], out[2] = scale * px, scale * py, scale * pz
