"""Read the winch controller's parameters (config/winch_control.yaml or a path)."""
from __future__ import annotations

from ..control.winch_controller import WinchControlParameters
from ..paths import resolve
from .kite_files import read_yaml
from .schema import ConfigError, build


def load_winch_control(name_or_path="winch_control") -> WinchControlParameters:
    """Winch controller parameters by name in config/ or by path; every field is checked."""
    path = resolve(name_or_path, ".", suffixes=(".yaml",))
    params = build(WinchControlParameters, read_yaml(path), path)
    if not params.f_low < params.f_high:
        raise ConfigError(path, "f_high", f"must be > f_low ({params.f_low}) (got {params.f_high})")
    return params
