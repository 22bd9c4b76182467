"""Read the winch parameters (config/winch.yaml or a path)."""
from __future__ import annotations

from ..model.winch import WinchParameters
from ..paths import resolve
from .kite_files import read_yaml
from .schema import build


def load_winch(name_or_path="winch") -> WinchParameters:
    """Winch parameters by name in config/ (`winch`) or by path; every field is checked."""
    path = resolve(name_or_path, ".", suffixes=(".yaml",))
    return build(WinchParameters, read_yaml(path), path)
