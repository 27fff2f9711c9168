"""Safety in water: the plans of the paper map and the two harbour-like maps, with and
without the default margin, sailed closed loop in their known current and in 20 Monte-Carlo
trials each (an unknown current of up to 0.2 m/s, gusts, mass and damping spread, start
errors). The margin's default (asvtraj.world.margins.DEFAULT_MARGIN) is sized from these numbers.

Run: `make bench` (or `.venv/bin/python bench/safety.py`), about 6 minutes on 2 cores.
"""

from __future__ import annotations

from dataclasses import replace

from _common import ROOT, header, write

from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario

SCENARIOS = ("paper", "marina", "harbour")
TRIALS = 20


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def main() -> None:
    lines = header("Safety in water", f"{TRIALS} trials per plan, seed 0; the default margin "
                   "against none (planner.margin: 0).")
    lines += ["| scenario | margin | objective | status | plan's least hull clearance m | "
              "closed loop max cross-track m | trials collided | trials max cross-track "
              "p50 / p95 / max m | trials final error p95 m | trials least hull clearance m "
              "| trials least area margin m |", "|" + "---|" * 11]
    for name in SCENARIOS:
        base = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        for label, margin in (("default", None), ("0", 0.0)):
            s = replace(base, planner=replace(base.planner, margin=margin))
            for r in plan(s, ("min_control", "min_acceleration"), simulate=True,
                          trials=TRIALS, workers=None):
                if r.experiment is None:
                    lines.append(f"| {name} | {label} | {r.objective} | {r.status} |" +
                                 " - |" * 7)
                    continue
                t = r.experiment.trials.as_dict()
                cross = t["max_cross_track_m"]
                least_area = min(run.row["min_area_margin"] for run in r.experiment.trials.runs)
                lines.append(
                    f"| {name} | {label} | {r.objective} | {r.status} | "
                    f"{_fmt(r.verification.min_hull_clearance)} | "
                    f"{_fmt(r.experiment.closed.metrics.max_cross_track)} | "
                    f"{t['collided']} of {t['runs']} | {_fmt(cross['p50'])} / "
                    f"{_fmt(cross['p95'])} / {_fmt(cross['max'])} | "
                    f"{_fmt(t['final_error_m']['p95'])} | "
                    f"{_fmt(t['min_hull_clearance_m']['min'])} | {_fmt(least_area)} |")
    write("safety.md", lines)


if __name__ == "__main__":
    main()
