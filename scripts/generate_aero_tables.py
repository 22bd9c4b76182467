#!/usr/bin/env python3
"""Generate the full-envelope aero tables of a kite from its geometry (thesis §5.2, docs/model.md §3).

    python scripts/generate_aero_tables.py KITE [--jobs N] [--step DEG] [--surfaces wing ht vt]
    python scripts/generate_aero_tables.py KITE --from-polars    # re-join the committed polars

Needs the optional tools: `pip install .[aero]` (NeuralFoil, AeroSandbox). Per surface:

1. 2D polars of the surface's airfoil from NeuralFoil at each strip's Reynolds number;
2. 3D C_L, C_D, C_M over -25°..25° from AeroSandbox's NonlinearLiftingLine: a lifting line whose
   circulation is solved to agree with the 2D polars at each strip's effective angle, as XFLR5's
   LLT does (the thesis' method), so stall comes from the sections. AeroSandbox's other
   `LiftingLine` linearises the sections with a 2π slope and does not iterate; it under-predicts
   C_Lmax. The VT is analysed with its mirror image (span 2h), as the thesis did; its
   coefficients act on the single fin's area. Flow: 35 m/s at sea level (ISA: rho 1.225,
   nu 1.46e-5; the thesis' XFLR5 runs used nu 1.5e-5), moment reference the quarter-MAC point;
3. the polar between its stall points (past them the lifting line has no unique solution), and
   from 5° beyond its range Kirke's post-stall correlation with the finite-AR factors, joined by
   a monotone cubic (PCHIP) and sampled at 1024 angles (kite_sim_ros.model.aero_tables.full_envelope_table).

Writes the table each surface's `aero_table` names in the kite definition (config/aero/
<kite>_<surface>.csv when it names none; the table the simulator reads), the lifting-line points
beside it (<table>_polar.csv) and docs/aero/<table prefix>_aero_tables.png. The AP2's tables are
named ap2_*: the thesis' kite and the calibrated one share its surfaces' geometry and tables.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from kite_sim_ros.io.aero_files import read_aero_csv, write_aero_csv
from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.aero_tables import attached_flow_points, full_envelope_table
from kite_sim_ros.model.geometry import aspect_ratio
from kite_sim_ros.paths import config_dir

VELOCITY = 35.0            # m/s, the thesis' XFLR5 LLT runs
ALPHA_RANGE = (-25.0, 25.0)
SPANWISE_RESOLUTION = 8
# Past stall IPOPT may find no solution; such a point is left out, as XFLR5's LLT leaves out
# unconverged points. The points it does find past stall are kept in the polar file but not used
# in the table: they depend on the number of strips (AP2 wing at 17°, C_L 1.46 / 1.43 / 1.25 with
# 8 / 12 / 16 strips); see model.aero_tables.attached_flow_points.
SURFACE_TITLES = {"wing": "wing", "ht": "horizontal tail", "vt": "vertical tail"}


def airfoil_name(name: str) -> str:
    """AeroSandbox's name of an airfoil ('NACA 4414' -> 'naca4414', 'FX 61-163' -> 'fx61163')."""
    return "".join(ch for ch in name.lower() if ch.isalnum())


def surface_airplane(kite, surface: str):
    """An AeroSandbox airplane holding one surface, mirrored about its root (eq 5.1 geometry)."""
    import aerosandbox as asb
    s = getattr(kite, surface)
    half_span = s.span if surface == "vt" else s.span / 2.0
    dihedral, sweep = math.radians(s.dihedral_deg), math.radians(s.le_sweep_deg)
    foil = asb.Airfoil(airfoil_name(s.airfoil))
    wing = asb.Wing(name=surface, symmetric=True, xsecs=[
        asb.WingXSec(xyz_le=[0.0, 0.0, 0.0], chord=s.root_chord, airfoil=foil),
        asb.WingXSec(xyz_le=[half_span * math.tan(sweep), half_span * math.cos(dihedral),
                             half_span * math.sin(dihedral)],
                     chord=s.root_chord * s.taper, airfoil=foil)])
    return asb.Airplane(wings=[wing], s_ref=wing.area(), c_ref=wing.mean_aerodynamic_chord(),
                        b_ref=wing.span(), xyz_ref=list(wing.aerodynamic_center()))


def is_symmetric(kite, surface: str) -> bool:
    """An uncambered section without dihedral: C_L and C_M are odd in α, C_D even."""
    s = getattr(kite, surface)
    return s.camber_pct == 0.0 and s.dihedral_deg == 0.0


def lifting_line_point(task):
    """C_L, C_D, C_M of one surface at one angle of attack (NaNs where IPOPT finds no solution)."""
    kite_name, surface, alpha = task
    import aerosandbox as asb
    import casadi
    if hasattr(casadi.GlobalOptions, "setNumpyMode"):
        casadi.GlobalOptions.setNumpyMode(-1)   # AeroSandbox relies on the legacy behaviour
    airplane = surface_airplane(load_kite(kite_name, check_tables=False), surface)
    try:
        result = asb.NonlinearLiftingLine(
            airplane=airplane, op_point=asb.OperatingPoint(velocity=VELOCITY, alpha=alpha),
            spanwise_resolution=SPANWISE_RESOLUTION).run()
    except RuntimeError:
        return surface, alpha, math.nan, math.nan, math.nan
    return surface, alpha, float(result["CL"]), float(result["CD"]), float(result["Cm"])




def lifting_line_polars(kite_name: str, surfaces, step: float, jobs: int) -> dict:
    """3D polars of the surfaces, the points computed in parallel, with a progress line."""
    kite = load_kite(kite_name, check_tables=False)
    alphas = np.arange(ALPHA_RANGE[0], ALPHA_RANGE[1] + 1e-9, step)
    # a symmetric surface needs only α >= 0; the rest is its mirror image
    tasks = [(kite_name, s, float(a)) for s in surfaces for a in alphas
             if a >= 0.0 or not is_symmetric(kite, s)]
    points = {s: {} for s in surfaces}
    left_out = []
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for done, (surface, alpha, *coefficients) in enumerate(pool.map(lifting_line_point, tasks), 1):
            points[surface][alpha] = coefficients
            if not np.isfinite(coefficients[0]):
                left_out.append(f"{surface} {alpha:+g}")
            elapsed = time.perf_counter() - start
            eta = elapsed / done * (len(tasks) - done)
            print(f"\r  lifting line {done}/{len(tasks)} ({surface} {alpha:+.0f}°)"
                  f"  {elapsed:5.0f} s elapsed, ~{eta:4.0f} s left", end="", flush=True)
    print()
    if left_out:
        print("  no lifting-line solution, left out: " + ", ".join(left_out) + " deg")
    polars = {}
    for s in surfaces:
        data = np.array([[a, *points[s][a]] for a in sorted(points[s])])
        if is_symmetric(kite, s):
            mirror = data[data[:, 0] > 0][::-1] * [-1.0, -1.0, 1.0, -1.0]
            data = np.vstack([mirror, data])
        data = data[np.isfinite(data[:, 1])]
        print(f"  {s}: polar {data[0, 0]:+g}..{data[-1, 0]:+g} deg ({len(data)} points)")
        polars[s] = tuple(data.T)
    return polars


def provenance(kite, surface: str) -> list[str]:
    """Header lines of a polar: generator, inputs and tool versions, so it says where it came from."""
    import aerosandbox
    import neuralfoil
    import scipy
    s = getattr(kite, surface)
    return [
        f"generator: scripts/generate_aero_tables.py (kite_sim_ros); kite {kite.name}, "
        f"surface {surface} ({SURFACE_TITLES[surface]})",
        f"airfoil: {s.airfoil}" + (" (stand-in for the unpublished FDD14)"
                                   if table_stem(kite, surface) == "ap2_wing" else ""),
        f"geometry: span {s.span} m{' (fin height, analysed mirrored: 2h)' if surface == 'vt' else ''}, "
        f"root chord {s.root_chord} m, taper {s.taper}, LE sweep {s.le_sweep_deg} deg, "
        f"dihedral {s.dihedral_deg} deg",
        f"3D: AeroSandbox NonlinearLiftingLine, {SPANWISE_RESOLUTION} strips a side, "
        f"NeuralFoil 2D polars, {VELOCITY} m/s ISA sea level, moment about the quarter-MAC point, "
        f"reference area = planform area; unsolved points left out"
        + ("; symmetric section: α < 0 mirrored" if is_symmetric(kite, surface) else ""),
        f"versions: aerosandbox {aerosandbox.__version__}, neuralfoil {neuralfoil.__version__}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}",
    ]


def post_stall_provenance(kite, surface: str) -> str:
    """The header line a table adds to its polar's: how the polar was joined to the post-stall model."""
    import scipy
    s = getattr(kite, surface)
    return (f"post-stall: the polar between its stall points; Kirke from 5 deg beyond its range, "
            f"camber {s.camber_pct} %, AR {aspect_ratio(kite, surface)} (docs/model.md §3); PCHIP "
            f"(scipy {scipy.__version__}) through the joined points; uniform samples over [-180, 180]")


def plot_tables(kite, tables: dict, polars: dict, path: Path) -> None:
    """C_L, C_D, C_M of every surface against α, like thesis Fig 5.5, and the same within ±40°
    with the lifting-line points: filled where the table uses them, open past stall."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 2, figsize=(13, 10), sharex="col")
    colours = {"wing": "tab:red", "ht": "tab:green", "vt": "tab:blue"}
    for surface, table in tables.items():
        alpha, *polar = polars[surface]
        used = np.zeros(len(alpha), bool)
        used[attached_flow_points(polar[0])] = True
        for row, values, raw, label in zip(axes, (table.cl, table.cd, table.cm), polar,
                                           ("$C_L$", "$C_D$", "$C_M$")):
            for ax in row:
                ax.plot(table.alpha_deg, values, color=colours[surface], label=SURFACE_TITLES[surface])
                ax.set_ylabel(label)
                ax.grid(True, alpha=0.3)
            row[1].plot(alpha[used], raw[used], ".", color=colours[surface], markersize=4)
            row[1].plot(alpha[~used], raw[~used], "o", mfc="none", color=colours[surface], markersize=4)
    axes[0, 0].legend()
    axes[0, 0].set_title(f"{kite.name}: full-envelope 3D coefficients")
    axes[0, 1].set_title("within ±40°: lifting line used (dots), past stall not used (circles)")
    axes[-1, 0].set_xlabel("angle of attack α [deg]")
    axes[-1, 0].set_xticks(range(-180, 181, 60))
    axes[-1, 1].set_xlabel("angle of attack α [deg]")
    axes[-1, 1].set_xlim(-40, 40)
    for ax, name in zip(axes[:, 1], ("cl", "cd", "cm")):      # y range of what is in view
        near = [getattr(t, name)[np.abs(t.alpha_deg) <= 40] for t in tables.values()]
        low, high = min(v.min() for v in near), max(v.max() for v in near)
        ax.set_ylim(low - 0.05 * (high - low), high + 0.05 * (high - low))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def table_stem(kite, surface: str) -> str:
    """The stem of a surface's table: the file its kite definition names, else <kite>_<surface>."""
    named = getattr(kite, surface).aero_table
    return Path(named).stem if named else f"{kite.name}_{surface}"


def read_polars(kite, surfaces, folder: Path):
    """The lifting-line points and header lines of polars written before (for --from-polars)."""
    polars, headers = {}, {}
    for surface in surfaces:
        path = folder / f"{table_stem(kite, surface)}_polar.csv"
        polar = read_aero_csv(path, full_range=False)
        polars[surface] = (polar.alpha_deg, polar.cl, polar.cd, polar.cm)
        headers[surface] = [line[2:] for line in path.read_text().splitlines()
                            if line.startswith("# ")]
    return polars, headers


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("kite")
    parser.add_argument("--surfaces", nargs="+", default=["wing", "ht", "vt"], choices=["wing", "ht", "vt"])
    parser.add_argument("--step", type=float, default=1.0, help="lifting-line angle step (deg)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=None, help="folder for the CSVs (config/aero)")
    parser.add_argument("--from-polars", action="store_true",
                        help="join the polars already in the folder again (after a change to the "
                             "post-stall join), without the lifting line")
    args = parser.parse_args(argv)
    kite = load_kite(args.kite, check_tables=False)
    out = args.out or config_dir() / "aero"
    if args.from_polars:
        polars, headers = read_polars(kite, args.surfaces, out)
    else:
        try:
            import aerosandbox  # noqa: F401
            import neuralfoil  # noqa: F401
        except ImportError as e:
            print(f"generate_aero_tables: needs the aero extra (pip install .[aero]): {e}", file=sys.stderr)
            return 2
        print(f"{kite.name}: lifting-line polars of {', '.join(args.surfaces)} on {args.jobs} processes")
        polars = lifting_line_polars(args.kite, args.surfaces, args.step, args.jobs)
        headers = {s: provenance(kite, s) for s in args.surfaces}
        for surface in args.surfaces:
            write_aero_csv(out / f"{table_stem(kite, surface)}_polar.csv", *polars[surface],
                           headers[surface])
    tables = {}
    for surface in args.surfaces:
        s = getattr(kite, surface)
        tables[surface] = t = full_envelope_table(*polars[surface], s.camber_pct, aspect_ratio(kite, surface))
        table = out / f"{table_stem(kite, surface)}.csv"
        write_aero_csv(table, t.alpha_deg, t.cl, t.cd, t.cm,
                       headers[surface] + [post_stall_provenance(kite, surface)])
        print(f"  wrote {table}")
    prefix = table_stem(kite, args.surfaces[0]).rsplit("_", 1)[0]
    figure = Path(__file__).resolve().parent.parent / "docs" / "aero" / f"{prefix}_aero_tables.png"
    plot_tables(kite, tables, polars, figure)
    print(f"  wrote {figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
