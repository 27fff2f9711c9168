"""Shared helpers for the benchmarks: medians of repeats and a markdown writer."""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def median_time(fn: Callable[[], object], repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def header(title: str, what: str) -> list[str]:
    return [f"# {title}", "",
            f"Written by `make bench` on {time.strftime('%Y-%m-%d')}, host {os.uname().nodename}"
            f" ({os.cpu_count()} cores), Python {platform.python_version()}. {what}", ""]


def write(name: str, lines: list[str]) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    text = "\n".join(lines) + "\n"
    (OUT / name).write_text(text)
    sys.stdout.write(text)


def ompl_setup(space, start: tuple[float, float], goal: tuple[float, float]):
    """OMPL's view of one of our free spaces: (space information, start, goal, validator),
    states and motions checked by ``space`` itself (the same FCL checks our RRT* makes).
    Keep the validator referenced while planning: OMPL holds it only weakly."""
    from ompl import base as ob

    b = space.bounds
    ss = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, b.x_min)
    bounds.setHigh(0, b.x_max)
    bounds.setLow(1, b.y_min)
    bounds.setHigh(1, b.y_max)
    ss.setBounds(bounds)
    si = ob.SpaceInformation(ss)
    si.setStateValidityChecker(lambda st: space.is_free((st[0], st[1])))

    class Motion(ob.MotionValidator):
        def checkMotion(self, a, c, *rest):  # noqa: N802 - OMPL's name
            return space.segment_free((a[0], a[1]), (c[0], c[1]))

    validator = Motion(si)
    si.setMotionValidator(validator)
    si.setup()
    a, z = ss.allocState(), ss.allocState()
    a[0], a[1] = start
    z[0], z[1] = goal
    return si, a, z, validator
