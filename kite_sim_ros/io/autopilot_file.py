"""Read the autopilot's settings (config/autopilot.yaml or a path), optionally with a scenario's
overrides on top; its `winch_control` names the winch controller's file."""
from __future__ import annotations

import dataclasses

from ..control.autopilot import PHASES, AutopilotSettings
from ..paths import resolve
from .kite_files import read_yaml
from .schema import ConfigError, build, merged
from .winch_control_file import load_winch_control


def load_autopilot(name_or_path="autopilot", overrides: dict | None = None,
                   overrides_path=None, prefix: str = "autopilot") -> AutopilotSettings:
    """Autopilot settings by name in config/ or by path; `overrides` (a scenario's `autopilot:`
    mapping, from the file overrides_path) replace single keys. Every field is checked."""
    path = resolve(name_or_path, ".", suffixes=(".yaml",))
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(path, "<top level>", "must be a mapping")
    winch_file = data.pop("winch_control", "winch_control")
    if not isinstance(winch_file, str):
        raise ConfigError(path, "winch_control", "must name a winch controller file")
    winch = load_winch_control(winch_file)
    build(AutopilotSettings, data, path)                      # the file alone, named as such
    if overrides:
        data = merged(data, overrides)
        settings = build(AutopilotSettings, data, overrides_path or path, prefix)
    else:
        settings = build(AutopilotSettings, data, path)
    c = settings.cycle
    if c.enabled and not c.min_length < c.max_length:
        raise ConfigError(overrides_path or path, f"{prefix}.cycle.max_length",
                          f"must be > min_length ({c.min_length}) (got {c.max_length})")
    for phase in PHASES:
        v = getattr(settings, phase).winch.v_set_in
        if v is not None and not -winch.v_ri_max <= v <= winch.v_ro_max:
            raise ConfigError(overrides_path or path, f"{prefix}.{phase}.winch.v_set_in",
                              f"must be within the winch controller's [-v_ri_max, v_ro_max] = "
                              f"[{-winch.v_ri_max}, {winch.v_ro_max}] m/s (got {v})")
    return dataclasses.replace(settings, winch_control=winch)
