"""A sweep's folder: `results.csv` and `results.parquet` (one row per run: the axis values under
their dotted keys, `run`, `status`, `error`, then the run's summary scalars) and `sweep.json`
(what was swept: the scenario, --set, --duration and the axes, so that --resume goes on with
the same sweep and refuses another). Both tables are rewritten whole, atomically, after every
run that finishes: a sweep that is killed keeps every run it finished."""
from __future__ import annotations

import json
import os
from pathlib import Path

RESULTS_CSV, RESULTS_PARQUET, MANIFEST = "results.csv", "results.parquet", "sweep.json"
FIRST_COLUMNS = ("run", "status", "error")


def _replace(path: Path, write) -> None:
    """write(tmp) then rename over `path`: a reader never sees half a file."""
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    os.replace(tmp, path)


class Results:
    """The rows of a sweep, in the order the runs finished, and their two files."""

    def __init__(self, folder: Path, axis_keys: list[str], rows: list[dict] | None = None):
        self.folder = Path(folder)
        self.axis_keys = list(axis_keys)
        self.rows = list(rows or [])

    @property
    def done(self) -> set[str]:
        return {row["run"] for row in self.rows}

    def columns(self) -> list[str]:
        """Axis keys, run, status, error, then every other key in the order first met."""
        columns = [*self.axis_keys, *FIRST_COLUMNS]
        for row in self.rows:
            columns += [key for key in row if key not in columns]
        return columns

    def add(self, row: dict) -> None:
        self.rows.append(row)
        self.write()

    def table(self):
        import pyarrow as pa

        def column(values):
            """Typed where the values share a type; as text where they do not (an axis of
            YAML values, `initial.trim_airspeed=22,none`)."""
            try:
                return pa.array(values)
            except (pa.ArrowInvalid, pa.ArrowTypeError):
                return pa.array([None if v is None else str(v) for v in values])
        return pa.table({c: column([row.get(c) for row in self.rows]) for c in self.columns()})

    def write(self) -> None:
        import pyarrow.csv
        import pyarrow.parquet
        table = self.table()
        _replace(self.folder / RESULTS_PARQUET, lambda p: pyarrow.parquet.write_table(table, p))
        _replace(self.folder / RESULTS_CSV, lambda p: pyarrow.csv.write_csv(table, p))


def read_rows(folder: Path) -> list[dict]:
    """The rows of a sweep's results.parquet ([] if it has none yet)."""
    path = Path(folder) / RESULTS_PARQUET
    if not path.is_file():
        return []
    import pyarrow.parquet
    return pyarrow.parquet.read_table(path).to_pylist()


def read_manifest(folder: Path) -> dict | None:
    path = Path(folder) / MANIFEST
    return json.loads(path.read_text()) if path.is_file() else None


def write_manifest(folder: Path, manifest: dict) -> None:
    _replace(Path(folder) / MANIFEST,
             lambda p: p.write_text(json.dumps(manifest, indent=2) + "\n"))
