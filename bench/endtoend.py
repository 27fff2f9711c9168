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


ROUNDS = 5
# The ratios before the whole route was solved at once by default (9b715cb, issue 13's "no
# slower than today"): with figures, and without.
BEFORE = (4.45, 2.89)


def walls(commands: dict[str, list[str]], rounds: int = ROUNDS) -> dict[str, float]:
    """The median wall time of each command over ``rounds`` rounds, the commands interleaved
    within each round, so that the machine's slow minutes fall on all of them alike."""
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(rounds):
        for name, cmd in commands.items():
            started = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
            times[name].append(time.perf_counter() - started)
    return {name: statistics.median(t) for name, t in times.items()}


def main() -> None:
    python = sys.executable
    plan = [str(BIN / "asvtraj"), "plan", "scenarios/paper.yaml", "--objective", "both"]
    with tempfile.TemporaryDirectory() as out:
        t = walls({"floor": [python, "-c", DEPENDENCIES],
                   "ours": [python, "-c", "import asvtraj.cli, asvtraj.pipeline, "
                            "asvtraj.output.run_files"],
                   "plan": [*plan, "--out", out],
                   "quiet": [*plan, "--out", out, "--no-figures"],
                   "fixed": [str(BIN / "asvtraj"), "plan", "scenarios/paper_fixed.yaml",
                             "--objective", "both", "--out", out]})
    floor, ours, plan, quiet, fixed = (t[k] for k in ("floor", "ours", "plan", "quiet", "fixed"))
    lines = header("End-to-end benchmark", f"Medians of {ROUNDS} rounds, each command in a "
                   "fresh process, the commands interleaved.")
    lines += ["| command | wall s | / import floor |", "|---|---|---|",
              f"| import the dependencies (the floor) | {floor:.2f} | 1.00 |",
              f"| import asvtraj's modules | {ours:.2f} | {ours / floor:.2f} |",
              f"| `asvtraj plan scenarios/paper.yaml --objective both` | {plan:.2f} | "
              f"{plan / floor:.2f} |",
              f"| the same, `--no-figures` | {quiet:.2f} | {quiet / floor:.2f} |",
              f"| `asvtraj plan scenarios/paper_fixed.yaml --objective both` | {fixed:.2f} | "
              f"{fixed / floor:.2f} |", "",
              f"Target: at most twice the import floor ({2 * floor:.2f} s): "
              f"{'met' if plan <= 2 * floor else 'missed'} for paper.yaml. No slower than "
              f"before the joint default ({BEFORE[0]:.2f}x with figures, {BEFORE[1]:.2f}x "
              f"without): {'met' if plan / floor <= BEFORE[0] else 'missed'} with figures, "
              f"{'met' if quiet / floor <= BEFORE[1] else 'missed'} without.", ""]
    # Where the time goes, in-process (imports excluded).
    from typer.testing import CliRunner

    from asvtraj.cli import app

    with tempfile.TemporaryDirectory() as out:
        CliRunner().invoke(app, ["plan", "scenarios/paper_fixed.yaml", "--out", out])  # warm
        prof = cProfile.Profile()
        prof.enable()
        CliRunner().invoke(app, ["plan", str(ROOT / "scenarios" / "paper.yaml"), "--objective",
                                 "both", "--out", out, "--workers", "1"])
        prof.disable()
    text = io.StringIO()
    stats = pstats.Stats(prof, stream=text)
    stats.sort_stats("cumulative").print_stats(r"asvtraj/(pipeline|backend|solve|report|plots|"
                                               r"rrtstar|waypoints|verify)\.py", 18)
    lines += ["## Profile of one in-process run, in one process (`--workers 1`; cumulative "
              "time, asvtraj functions)", "",
              "```", *[ln for ln in text.getvalue().splitlines() if ln.strip()][-22:], "```"]
    write("endtoend.md", lines)


if __name__ == "__main__":
    main()
