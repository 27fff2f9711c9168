"""End-to-end benchmark: the wall time of `asvtraj plan scenarios/paper.yaml --objective both`
in a fresh process, against the floor of merely importing its dependencies in one.

Run: `make bench` (or `.venv/bin/python bench/endtoend.py`).
"""

from __future__ import annotations

import cProfile
import io
import pstats
import statistics
import subprocess
import sys
import tempfile
import time

from _common import ROOT, header, write

DEPENDENCIES = ("import casadi, fcl, numpy, scipy.spatial, scipy.integrate, scipy.optimize, "
                "matplotlib.pyplot, pydantic, typer, yaml, rich")
BIN = ROOT / ".venv" / "bin"


def wall(cmd: list[str], repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def main() -> None:
    python = sys.executable
    floor = wall([python, "-c", DEPENDENCIES])
    ours = wall([python, "-c", "import asvtraj.cli, asvtraj.pipeline, asvtraj.report"])
    with tempfile.TemporaryDirectory() as out:
        plan = wall([str(BIN / "asvtraj"), "plan", "scenarios/paper.yaml", "--objective",
                     "both", "--out", out])
        quiet = wall([str(BIN / "asvtraj"), "plan", "scenarios/paper.yaml", "--objective",
                      "both", "--out", out, "--no-figures"])
        fixed = wall([str(BIN / "asvtraj"), "plan", "scenarios/paper_fixed.yaml",
                      "--objective", "both", "--out", out])
    lines = header("End-to-end benchmark", "Medians of 3 runs, each in a fresh process.")
    lines += ["| command | wall s | / import floor |", "|---|---|---|",
              f"| import the dependencies (the floor) | {floor:.2f} | 1.00 |",
              f"| import asvtraj's modules | {ours:.2f} | {ours / floor:.2f} |",
              f"| `asvtraj plan scenarios/paper.yaml --objective both` | {plan:.2f} | "
              f"{plan / floor:.2f} |",
              f"| the same, `--no-figures` | {quiet:.2f} | {quiet / floor:.2f} |",
              f"| `asvtraj plan scenarios/paper_fixed.yaml --objective both` | {fixed:.2f} | "
              f"{fixed / floor:.2f} |", "",
              f"Target: at most twice the import floor ({2 * floor:.2f} s): "
              f"{'met' if plan <= 2 * floor else 'missed'} for paper.yaml.", ""]
    # Where the time goes, in-process (imports excluded).
    from typer.testing import CliRunner

    from asvtraj.cli import app

    with tempfile.TemporaryDirectory() as out:
        CliRunner().invoke(app, ["plan", "scenarios/paper_fixed.yaml", "--out", out])  # warm
        prof = cProfile.Profile()
        prof.enable()
        CliRunner().invoke(app, ["plan", str(ROOT / "scenarios" / "paper.yaml"), "--objective",
                                 "both", "--out", out])
        prof.disable()
    text = io.StringIO()
    stats = pstats.Stats(prof, stream=text)
    stats.sort_stats("cumulative").print_stats(r"asvtraj/(pipeline|backend|solve|report|plots|"
                                               r"rrtstar|waypoints|verify)\.py", 18)
    lines += ["## Profile of one in-process run (cumulative time, asvtraj functions)", "",
              "```", *[ln for ln in text.getvalue().splitlines() if ln.strip()][-22:], "```"]
    write("endtoend.md", lines)


if __name__ == "__main__":
    main()
