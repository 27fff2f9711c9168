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
