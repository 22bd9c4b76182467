"""Build frozen dataclasses from parsed YAML, with one clear error naming the file and the field.

The bounds come from the dataclasses' fields (model/fields.py: gt, ge, lt, le, choices, length,
and each class's cross-field check()), so every source (YAML, the thesis' text format,
scenarios, `--set`, ROS parameters, Python) is validated by the same rules; here the file's
types become the annotations' and a failure names the file, the line where known and the field.
"""
from __future__ import annotations

import dataclasses
import re
import typing
from pathlib import Path

from ..model.fields import SettingError, check_value, hints, optional_base, validate


class ConfigError(ValueError):
    """A configuration file is wrong; names the file, the field and (where known) the line."""

    def __init__(self, path, field: str, message: str, line: int | None = None):
        self.path, self.field, self.line = str(path), field, line
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {field}: {message}")


def _convert(tp, value, path, name, default=None):
    """`value` as read from a file (YAML numbers, lists, mappings) as the annotation `tp` wants
    it: ints as floats, lists as tuples, mappings as dataclasses (built, so checked; the keys a
    mapping leaves out keep `default`'s values, the field's own default, which need not be the
    class's: the autopilot's reel-out phase is not a PhaseSettings()). The bounds are the
    dataclass's own (model/fields.py)."""
    base, optional = optional_base(tp)
    if value is None or (optional and value == "none"):
        if optional:
            return None
        raise ConfigError(path, name, "must not be empty")
    if typing.get_origin(base) is typing.Union:       # e.g. str | tuple: the first that fits
        for option in typing.get_args(base):
            try:
                converted = _convert(option, value, path, name)
                check_value(converted, option, {}, name)
                return converted
            except (ConfigError, SettingError):
                continue
        raise ConfigError(path, name, f"has the wrong type (got {value!r})")
    if dataclasses.is_dataclass(base):
        return build(base, value, path, prefix=name,
                     defaults=default if isinstance(default, base) else None)
    if base is tuple or typing.get_origin(base) is tuple:
        args = typing.get_args(base)
        item = args[0] if args else float        # tuple[X, ...]; a bare tuple holds numbers
        if not isinstance(value, (list, tuple)):
            raise ConfigError(path, name, f"must be a list (got {value!r})")
        return tuple(_convert(item, v, path, f"{name}[{i}]") for i, v in enumerate(value))
    if base is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def nest_dotted(flat: dict) -> dict:
    """{"a.b": 1, "a.c": 2} → {"a": {"b": 1, "c": 2}}: dotted names into nested mappings."""
    tree: dict = {}
    for dotted, value in flat.items():
        node = tree
        *parents, leaf = dotted.split(".")
        for key in parents:
            node = node.setdefault(key, {})
        node[leaf] = value
    return tree


def assignments(items) -> dict:
    """["a.b=1", "c=x"] → {"a": {"b": 1}, "c": "x"}: command-line overrides, each value read as
    YAML; raises ValueError on an item that is not KEY=VALUE."""
    import yaml
    flat = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{item!r}: give KEY=VALUE (a dotted key, a YAML value)")
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str) and _NUMBER.fullmatch(parsed.strip()):
            parsed = float(parsed)          # YAML 1.1 reads 1e-6 (no dot) as text
        flat[key.strip()] = parsed
    return nest_dotted(flat)


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def merged(base: dict, overrides: dict) -> dict:
    """`base` with the keys of `overrides` replaced, nested mappings key by key."""
    out = dict(base)
    for key, value in overrides.items():
        nested = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = merged(out[key], value) if nested else value
    return out


def _field_default(f: dataclasses.Field):
    """A field's declared default (its factory's product), MISSING if it has none."""
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def build(cls, data, path: str | Path, prefix: str = "", defaults=None):
    """An instance of dataclass `cls` from a mapping, the keys it leaves out at `defaults`' values
    (an instance of cls; None: the class's defaults); raises ConfigError on the first bad field
    (its dotted name under `prefix`). Nothing is half-built."""
    if not isinstance(data, dict):
        raise ConfigError(path, prefix or "<top level>", f"must be a mapping (got {data!r})")
    fields = [f for f in dataclasses.fields(cls) if f.init]
    known = {f.name for f in fields}
    unknown = sorted(set(map(str, data)) - known)
    if unknown:
        key = unknown[0] if unknown[0].isidentifier() else repr(unknown[0])[:40]
        where = f"{prefix}.{key}" if prefix else key
        raise ConfigError(path, where, f"unknown key (known: {', '.join(sorted(known))})")
    annotations = hints(cls)
    kwargs = {}
    for f in fields:
        name = f"{prefix}.{f.name}" if prefix else f.name
        default = getattr(defaults, f.name) if defaults is not None else _field_default(f)
        if f.name not in data:
            if defaults is None and default is dataclasses.MISSING:
                raise ConfigError(path, name, "missing")
            if defaults is not None:
                kwargs[f.name] = default
            continue
        kwargs[f.name] = _convert(annotations[f.name], data[f.name], path, name, default)
        try:                            # field by field, so the first bad one in the file is named
            check_value(kwargs[f.name], annotations[f.name], f.metadata, name)
        except SettingError as e:
            raise ConfigError(path, e.field, e.message) from None
    try:
        instance = cls(**kwargs)
        if not hasattr(cls, "__post_init__"):
            validate(instance)          # a dataclass that does not check itself
    except SettingError as e:
        raise ConfigError(path, f"{prefix}.{e.field}" if prefix else e.field, e.message) from None
    return instance
