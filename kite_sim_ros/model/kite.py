"""Kite definition: the data of the thesis input files (Appendix A, F.1) as plain dataclasses.

Stations follow the input file: FS from the nose, positive aft; BL from the centre line, positive
right; WL from cg level, positive up (MODEL.md §1). Angles in degrees where the file has degrees.
Bounds live in the field metadata so that every loader validates the same way.
"""
from __future__ import annotations

from dataclasses import dataclass, field


def positive(doc: str = ""):
    """A float field that must be > 0."""
    return field(metadata={"gt": 0.0, "doc": doc})


_REQUIRED = object()


def bounded(doc: str = "", default=_REQUIRED, **bounds):
    """A float field with bounds gt/ge/lt/le (and a default, if given)."""
    if default is _REQUIRED:
        return field(metadata={**bounds, "doc": doc})
    return field(default=default, metadata={**bounds, "doc": doc})


@dataclass(frozen=True)
class Station:
    """A point in input-file stations (m)."""
    fs: float
    bl: float
    wl: float


@dataclass(frozen=True)
class MassProperties:
    """Mass (kg) and inertia tensor entries (kg m²) about the cg, in the body frame."""
    mass: float = positive()
    Ixx: float = positive()
    Iyy: float = positive()
    Izz: float = positive()
    Ixy: float = 0.0
    Ixz: float = 0.0
    Iyz: float = 0.0


@dataclass(frozen=True)
class ControlSurface:
    """A flap on a surface: aileron, elevator or rudder."""
    chord_pct: float = bounded("flap chord, % of the surface chord", gt=0.0, lt=100.0)
    max_deflection_deg: float = bounded("|deflection| limit", gt=0.0, le=90.0)
    # the actuator (servo and linkage), which the thesis did not model (its §7.4.2 and §8 ask
    # for smoothing): a first-order lag behind the command, then a slew-rate limit. The defaults
    # are those of a loaded hobby servo (about 0.25 s per 60 deg unloaded), not measured values.
    rate_limit_deg_s: float = bounded("slew-rate limit of the deflection", default=200.0, gt=0.0)
    time_constant: float = bounded("first-order lag, s (0: none)", default=0.05, ge=0.0, le=5.0)


@dataclass(frozen=True)
class Surface:
    """One lifting surface. For the VT, `span` is the fin height h (eq 5.1 then uses b = 2h)."""
    span: float = positive()
    taper: float = bounded("tip chord / root chord", gt=0.0, le=1.0)
    root_chord: float = positive()
    dihedral_deg: float = bounded(ge=-45.0, le=45.0)
    le_sweep_deg: float = bounded(gt=-60.0, lt=60.0)
    leading_edge: Station
    control: ControlSurface
    incidence_deg: float = bounded(ge=-20.0, le=20.0, default=0.0)
    airfoil: str = "unspecified"
    camber_pct: float = bounded("max camber, % chord (Kirke's xi)", ge=0.0, lt=20.0, default=0.0)
    aspect_ratio: float | None = bounded("AR for the post-stall factors; None: from geometry",
                                         gt=0.0, default=None)
    aero_table: str | None = None


@dataclass(frozen=True)
class Fuselage:
    """Fuselage data for Raymer's drag estimate (thesis §6.2.2)."""
    length: float = positive()
    max_diameter: float = positive()
    top_area: float = positive()
    side_area: float = positive()


@dataclass(frozen=True)
class KiteDefinition:
    """A rigid-wing kite: mass properties, cg, three surfaces and an optional fuselage."""
    name: str
    mass_properties: MassProperties
    cg: Station
    wing: Surface
    ht: Surface
    vt: Surface
    description: str = ""
    fuselage: Fuselage | None = None

    SURFACES = ("wing", "ht", "vt")
