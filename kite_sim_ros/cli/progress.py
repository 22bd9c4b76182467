"""Progress of long work, whether or not stderr is a terminal: a bar updated a few times a
second on a terminal (tqdm), otherwise a plain line every PLAIN_INTERVAL seconds of wall time
and at the end, so that CI logs and `| tee` show it too."""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager

PLAIN_INTERVAL = 10.0      # s of wall time between the lines of a non-terminal


@contextmanager
def progress_bar(total: float, unit: str, label: str = "", stream=None):
    """A callable `update(done)` (done: how far, in units of `total`; an int total counts
    whole units: runs, files)."""
    stream = stream or sys.stderr
    digits = 0 if isinstance(total, int) else 1
    if stream.isatty():
        from tqdm import tqdm
        with tqdm(total=round(total, 2), unit=unit, file=stream, mininterval=0.25,
                  desc=label or None,
                  bar_format=f"{{l_bar}}{{bar}}| {{n:.{digits}f}}/{{total:.{digits}f}} " + unit
                  + " [{elapsed}<{remaining}]") as bar:
            def update(done):
                bar.update(round(done - bar.n, 6))
            yield update
        return
    start = last = time.monotonic()
    state = {"done": 0.0}

    def update(done):
        nonlocal last
        state["done"] = done
        now = time.monotonic()
        if now - last >= PLAIN_INTERVAL:
            last = now
            print(f"{label + ': ' if label else ''}{done:.{digits}f} / {total:.{digits}f} {unit} "
                  f"({100.0 * done / total:.0f} %, {now - start:.0f} s)", file=stream, flush=True)
    yield update
    done = state["done"]
    print(f"{label + ': ' if label else ''}{done:.{digits}f} / {total:.{digits}f} {unit} done in "
          f"{time.monotonic() - start:.1f} s", file=stream, flush=True)
