"""A sweep's figures, from its rows: the power curve (mean cycle power against the wind at the
operating height, with the spread of the cycles' mean powers), tether force and reel speeds
against that wind, and the success map over the first two axes. A sweep over more than the
wind draws one curve per value of the other axes (the wind axis: the one whose key ends in
v_ref, else the first)."""
from __future__ import annotations

import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from ..analysis.cycles import ENVELOPE_BAND_FRACTION, ENVELOPE_CYCLES, in_envelope  # noqa: E402

OUTCOMES = (("in the envelope", "tab:green"), ("flew, outside the envelope", "gold"),
            ("crashed", "tab:red"), ("failed", "0.55"), ("not run", "white"),
            ("cut out", "tab:blue"))
ENVELOPE_TEXT = (f"envelope: {ENVELOPE_CYCLES} cycles in a row of positive net energy, no crash,\n"
                 f"the force in its band {ENVELOPE_BAND_FRACTION:.0%} of the force-controlled time")


def wind_axis(axis_keys: list[str]) -> str:
    return next((k for k in axis_keys if k.endswith("v_ref")), axis_keys[0])


def _groups(rows, axis_keys):
    """(label, rows sorted by the wind at height) per combination of the non-wind axes."""
    others = [k for k in axis_keys if k != wind_axis(axis_keys)]

    def key(row):
        return tuple(row.get(k) for k in others)
    for values, members in itertools.groupby(sorted(rows, key=lambda r: repr(key(r))), key=key):
        label = ", ".join(f"{k}={v}" for k, v in zip(others, values))
        flown = [r for r in members if r.get("wind_at_height") is not None]
        yield label, sorted(flown, key=lambda r: r["wind_at_height"])


def _column(rows, key, scale=1.0):
    return np.array([np.nan if r.get(key) is None else r[key] * scale for r in rows], float)


def power_curve(rows, axis_keys, title: str):
    fig, ax = plt.subplots(figsize=(8, 5))
    for label, group in _groups(rows, axis_keys):
        flown = [r for r in group if r["status"] == "ok"]
        wind = _column(flown, "wind_at_height")
        power = _column(flown, "mean_cycle_power", 1e-3)
        line, = ax.plot(wind, power, "-", label=label or None)
        ax.fill_between(wind, _column(flown, "cycle_power_min", 1e-3),
                        _column(flown, "cycle_power_max", 1e-3), color=line.get_color(), alpha=0.2)
        inside = np.array([in_envelope(r) for r in flown], bool)
        ax.plot(wind[inside], power[inside], "o", color=line.get_color())
        ax.plot(wind[~inside], power[~inside], "o", mfc="white", color=line.get_color())
        crashed = _column([r for r in group if r["status"] == "crashed"], "wind_at_height")
        ax.plot(crashed, np.zeros(crashed.size), "x", color="tab:red")
        cut_out = _column([r for r in group if r["status"] == "cut_out"], "wind_at_height")
        ax.plot(cut_out, np.zeros(cut_out.size), "v", color="tab:blue")
        ax.plot(wind, _column(flown, "mean_power_reel_out", 1e-3), ":", color=line.get_color())
        ax.plot(wind, _column(flown, "power_quasi_steady_reel_out", 1e-3), "--",
                color=line.get_color())
    ax.axhline(0.0, color="0.5", linewidth=0.8)
    ax.set_xlabel("wind at the mean operating height [m/s]")
    ax.set_ylabel("mean cycle power [kW]")
    ax.set_title(f"{title}\nsolid: mean cycle power (filled: in the envelope; band: the cycles' "
                 "spread; x: crashed; v: cut out)\ndotted: the reel-out's mean power; "
                 "dashed: the quasi-steady "
                 "theory's at the reel-out's states (eq 7.2)", fontsize=8)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[1]:
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def forces_and_speeds(rows, axis_keys, title: str):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for label, group in _groups(rows, axis_keys):
        wind = _column(group, "wind_at_height")
        prefix = f"{label}: " if label else ""
        line, = top.plot(wind, _column(group, "force_max_active"), "^-",
                         label=f"{prefix}max while force-controlled")
        colour = line.get_color()
        top.plot(wind, _column(group, "force_mean_reel_out"), "o--", color=colour,
                 label=f"{prefix}reel-out mean")
        top.plot(wind, _column(group, "force_quasi_steady_reel_out"), "-.", color=colour,
                 alpha=0.6, label=f"{prefix}reel-out mean, quasi-steady theory")
        top.plot(wind, _column(group, "force_min_active"), "v:", color=colour,
                 label=f"{prefix}min while force-controlled")
        bottom.plot(wind, _column(group, "reel_out_speed_mean"), "o-", color=colour,
                    label=f"{prefix}reel-out")
        bottom.plot(wind, _column(group, "reel_in_speed_mean"), "s--", color=colour,
                    label=f"{prefix}reel-in")
    top.set_ylabel("tether force at the winch [N]")
    bottom.set_ylabel("mean reel speed [m/s]")
    bottom.set_xlabel("wind at the mean operating height [m/s]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    top.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def outcome(row: dict | None) -> int:
    """The row's index in OUTCOMES."""
    if row is None:
        return 4
    if row["status"] == "ok":
        return 0 if in_envelope(row) else 1
    return {"crashed": 2, "cut_out": 5}.get(row["status"], 3)


def success_map(rows, axes, title: str):
    """Cells over the first axis (x) and the second (y), one panel per value of the others."""
    x_axis, y_axis = axes[0], axes[1] if len(axes) > 1 else None
    rest = axes[2:]
    panels = list(itertools.product(*(a.values for a in rest))) or [()]
    by_point = {tuple(repr(r.get(a.key)) for a in axes): r for r in rows}
    fig, grid = plt.subplots(len(panels), 1, figsize=(max(8, 0.5 * len(x_axis.values) + 2),
                                                       (1.6 + 0.35 * (len(y_axis.values) if y_axis else 1))
                                                       * len(panels)), squeeze=False)
    cmap = ListedColormap([colour for _, colour in OUTCOMES])
    for ax, fixed in zip(grid[:, 0], panels):
        ys = y_axis.values if y_axis else (None,)
        cells = np.zeros((len(ys), len(x_axis.values)), int)
        for i, y in enumerate(ys):
            for j, x in enumerate(x_axis.values):
                point = (x,) + ((y,) if y_axis else ()) + tuple(fixed)
                row = by_point.get(tuple(map(repr, point)))
                cells[i, j] = outcome(row)
                if row is not None and row.get("mean_cycle_power") is not None:
                    ax.text(j, i, f"{row['mean_cycle_power'] / 1e3:.1f}", ha="center",
                            va="center", fontsize=6)
        ax.imshow(cells, cmap=cmap, vmin=0, vmax=len(OUTCOMES) - 1, aspect="auto",
                  origin="lower")
        ax.set_xticks(range(len(x_axis.values)), [f"{v}" for v in x_axis.values], fontsize=7,
                      rotation=45 if len(x_axis.values) > 10 else 0)
        ax.set_xlabel(x_axis.key)
        ax.set_yticks(range(len(ys)), [f"{v}" for v in ys] if y_axis else [""], fontsize=7)
        if y_axis:
            ax.set_ylabel(y_axis.key)
        if rest:
            ax.set_title(", ".join(f"{a.key}={v}" for a, v in zip(rest, fixed)), fontsize=8)
    handles = [plt.Rectangle((0, 0), 1, 1, facecolor=c, edgecolor="0.3") for _, c in OUTCOMES]
    fig.legend(handles, [name for name, _ in OUTCOMES], loc="upper center", ncol=3, fontsize=7)
    fig.suptitle(f"{title}\n{ENVELOPE_TEXT}; numbers: mean cycle power [kW]", fontsize=8, y=0.0,
                 va="bottom")
    fig.tight_layout(rect=(0, 0.12, 1, 0.88))
    return fig


def draw_all(rows, axes, title: str, folder) -> list:
    """The three figures as PNGs in `folder`; returns their paths."""
    keys = [a.key for a in axes]
    paths = []
    for name, fig in (("power_curve.png", power_curve(rows, keys, title)),
                      ("forces_and_speeds.png", forces_and_speeds(rows, keys, title)),
                      ("success_map.png", success_map(rows, axes, title))):
        fig.savefig(folder / name, dpi=110)
        plt.close(fig)
        paths.append(folder / name)
    return paths
