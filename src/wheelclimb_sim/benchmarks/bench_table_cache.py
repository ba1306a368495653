"""Contact table cache: loading each table from disk beside building it (the baseline), one run.

Run: cd /work/main && . ./env.sh && python src/wheelclimb_sim/benchmarks/bench_table_cache.py

For the rig's and the full-scale pair, at the default steps and at half steps (the converged-
truth check's), the rigid geometry table and the elastic branch tables: the build a process
pays without the cache, the write that stores it, the load that replaces the build in every
later process (through ``table_cache.load_or_build``, as ``from_pair`` does), and the file's
size. The cache directory is a temporary one, removed at the end; one build of each (half-step
branch tables take tens of seconds), so expect a few percent of noise on a shared machine.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from wheelclimb_sim.contact import branches as cb
from wheelclimb_sim.contact import geometry as cg
from wheelclimb_sim.contact import table_cache as tc
from wheelclimb_sim.contact.profiles import builtin_pair

PAIRS = ("scale_rig", "full_scale")
STEP_SCALES = (1.0, 0.5)


def _timed(function: Callable[[], object]) -> tuple[object, float]:
    start = time.perf_counter()
    result = function()
    return result, time.perf_counter() - start


def _measure(kind: str, settings: dict, build: Callable, restore: Callable) -> tuple:
    """The table and (build s, write s, load s, file MB) of it, in an empty cache directory."""
    built_in = []

    def timed_build():
        table, seconds = _timed(build)
        built_in.append(seconds)
        return table

    table, total = _timed(lambda: tc.load_or_build(kind, settings, timed_build, restore))
    _, load = _timed(lambda: tc.load_or_build(kind, settings, _no_build, restore))
    size = sum(p.stat().st_size for p in tc.cache_dir().glob(f"{kind}-*.npz"))
    for path in tc.cache_dir().glob("*.npz"):
        path.unlink()
    return table, (built_in[0], total - built_in[0], load, size / 1e6)


def _no_build():
    raise RuntimeError("the table was not loaded from the cache")


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="bench-table-cache-") as directory:
        os.environ[tc.CACHE_DIR_ENV] = directory
        print(f"cache: {Path(directory)} (temporary); format key {tc.format_key()[:12]}")
        print(f"{'table':9} {'pair':10} {'steps':>5} {'nodes':>9} {'build s':>8} "
              f"{'write s':>8} {'load s':>7} {'build/load':>10} {'MB':>6}")  # fmt: skip
        for name in PAIRS:
            _pair_rows(name)


def _pair_rows(name: str) -> None:
    pair = builtin_pair(name)
    key = cg._pair_key(pair)
    cg.ContactGeometry.from_pair(pair)  # in memory: the branch tables take their y range from it
    for scale in STEP_SCALES:
        step = cg.default_step_m(pair) * scale
        table, figures = _measure(
            "geometry",
            {"pair": key, "step_m": step},
            lambda step=step: cg.ContactGeometry(pair, step),
            lambda state: cg.ContactGeometry.restored(pair, state),
        )
        _print("geometry", name, scale, table.y_grid_m.size, figures)
    for scale in STEP_SCALES:
        y_step, roll_step = cb.default_steps(pair, scale)
        table, figures = _measure(
            "branches",
            {"pair": key, "y_step_m": y_step, "roll_step_rad": roll_step},
            lambda y=y_step, r=roll_step: cb.ContactBranches(pair, y, r),
            lambda state: cb.ContactBranches.restored(pair, state),
        )
        _print("branches", name, scale, table.y_grid_m.size * table.roll_grid_rad.size, figures)


def _print(kind: str, name: str, scale: float, nodes: int, figures: tuple[float, ...]) -> None:
    build, write, load, size = figures
    print(f"{kind:9} {name:10} {scale:5.2g} {nodes:9d} {build:8.2f} {write:8.2f} {load:7.3f} "
          f"{build / load:9.0f}x {size:6.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
