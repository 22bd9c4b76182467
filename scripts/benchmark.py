#!/usr/bin/env python3
"""Benchmarks of kite_sim_ros, printed as tables. Timings are measured here, never asserted in tests.

    python scripts/benchmark.py [--repeat N] [SECTION ...]

Sections: particles (basin-hopping fit cold versus cached load).
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.sim.particle_cache import load_particle_model


def bench_particles(repeat: int) -> None:
    print("Particle model: basin-hopping fit (cold) versus cache hit (warm)")
    print(f"{'kite':<8}{'cold s':>10}{'warm ms':>10}{'ratio':>10}   bar: cold < 10 s, warm < 0.5 s")
    for name in ("ap2", "sgs136"):
        kite = load_kite(name)
        cold, warm = [], []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                load_particle_model(kite, directory=Path(tmp))
                cold.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                _, cached = load_particle_model(kite, directory=Path(tmp))
                warm.append(time.perf_counter() - t0)
                assert cached
        c, w = statistics.median(cold), statistics.median(warm)
        print(f"{name:<8}{c:>10.3f}{1000 * w:>10.2f}{c / w:>10.0f}")


SECTIONS = {"particles": bench_particles}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("sections", nargs="*", help=f"any of {', '.join(SECTIONS)} (default all)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    unknown = set(args.sections) - set(SECTIONS)
    if unknown:
        parser.error(f"unknown section {', '.join(sorted(unknown))}")
    for name in args.sections or SECTIONS:
        SECTIONS[name](args.repeat)
        print()


if __name__ == "__main__":
    main()
