"""A sweep's runs: the product of its axes, each axis a dotted scenario key (any key that
`kite_run --set` takes) and its values, `KEY=START:STOP:STEP` (STOP included) or `KEY=V1,V2,...`
(YAML values: numbers, names). Ranges are stepped in decimal arithmetic, so that
`environment.v_ref=8:12:0.1` gives 9.3 and not 9.299999999999999, and a run's values print
(and are found again by --resume) as typed."""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation

from ..io.schema import assignments, nest_dotted

MAX_RUNS = 100_000     # a typo in STEP should not queue billions of runs


@dataclass(frozen=True)
class Axis:
    """One swept key and its values, in order."""
    key: str
    values: tuple


def _decimal(text: str, item: str) -> Decimal:
    try:
        value = Decimal(text.strip())
    except InvalidOperation:
        raise ValueError(f"--axis {item}: {text.strip()!r} is not a number") from None
    if not value.is_finite():
        raise ValueError(f"--axis {item}: {text.strip()!r} is not a finite number")
    return value


def _range(text: str, item: str) -> tuple:
    """START:STOP:STEP with STOP included (when the steps reach it); ints stay ints."""
    start, stop, step = (_decimal(part, item) for part in text.split(":"))
    if step <= 0:
        raise ValueError(f"--axis {item}: STEP must be positive")
    if stop < start:
        raise ValueError(f"--axis {item}: STOP must not be below START")
    count = int((stop - start) / step) + 1
    if count > MAX_RUNS:
        raise ValueError(f"--axis {item}: {count} values (at most {MAX_RUNS})")
    integral = all(v == v.to_integral_value() and "." not in t and "e" not in t.lower()
                   for v, t in zip((start, stop, step), text.split(":")))
    values = (start + k * step for k in range(count))
    return tuple(int(v) if integral else float(v) for v in values)


def parse_axis(item: str) -> Axis:
    """`KEY=START:STOP:STEP` or `KEY=V1,V2,...` as an Axis; ValueError in one line otherwise."""
    key, sep, spec = item.partition("=")
    key = key.strip()
    if not sep or not key or not spec.strip():
        raise ValueError(f"--axis {item!r}: give KEY=START:STOP:STEP or KEY=V1,V2,...")
    if spec.count(":") == 2:
        values = _range(spec, item)
    elif ":" in spec:
        raise ValueError(f"--axis {item}: a range is START:STOP:STEP")
    else:      # each value read as YAML, as --set reads it
        values = tuple(assignments([f"v={part.strip()}"])["v"] for part in spec.split(","))
    if len(set(map(repr, values))) != len(values):
        raise ValueError(f"--axis {item}: a value repeats")
    return Axis(key, values)


def grid(axes: list[Axis]) -> list[dict]:
    """Every run of the product of `axes` as {dotted key: value}, the last axis fastest."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise ValueError(f"--axis: {next(k for k in keys if keys.count(k) > 1)} given twice")
    total = 1
    for a in axes:
        total *= len(a.values)
    if total > MAX_RUNS:
        raise ValueError(f"--axis: {total} runs (at most {MAX_RUNS})")
    return [dict(zip(keys, values)) for values in itertools.product(*(a.values for a in axes))]


def run_name(point: dict) -> str:
    """A run's name: its axis values as KEY=VALUE, comma-separated (--resume matches on it)."""
    return ",".join(f"{key}={value!r}" if isinstance(value, str) else f"{key}={value}"
                    for key, value in point.items())


def overrides(point: dict) -> dict:
    """A run's axis values as load_scenario's nested overrides."""
    return nest_dotted(point)
