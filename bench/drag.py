"""Plans the real boat can follow (issue 25): every preset with its measured quadratic drag in
the planner's model, sailed on a simulated boat with that drag (plus added mass and thruster
lag), closed loop, open loop and in 20 Monte-Carlo trials; and, for comparison, the paper's
linear model planning for a boat that has the drag.

Run: `make bench` (or `.venv/bin/python bench/drag.py`), about 40 minutes on 2 cores. The
table is rewritten after every case, so an interrupted run keeps what it measured.
"""

from __future__ import annotations

import re
from dataclasses import replace

import yaml
from _common import ROOT, header, write

from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import SimulationSettings

TRIALS = 20
SCENARIOS = ROOT / "scenarios"
OTTER_SIM = "simulation: {added_mass: [5.5, 82.5, 25.1], thruster_time_constant: 0.1}\n"


def _paper(vessel: str, extra: str = "") -> object:
    text = re.sub(r"(?m)^vessel: .*$", f"vessel: {vessel}", (SCENARIOS / "paper.yaml")
                  .read_text()) + extra
    data = yaml.safe_load(text)
    data["name"] = f"paper_{vessel}"
    return parse_scenario(data)


CASES = [  # label, scenario, Monte-Carlo trials
    ("paper map, Kingfisher (real drag)", lambda: _paper("kingfisher"), TRIALS),
    ("marina, Kingfisher", lambda: load_scenario(SCENARIOS / "marina.yaml"), TRIALS),
    ("harbour, Kingfisher", lambda: load_scenario(SCENARIOS / "harbour.yaml"), TRIALS),
    ("paper map, Heron", lambda: _paper("heron"), TRIALS),
    ("paper map, Otter (its added mass, 0.1 s lag)", lambda: _paper("otter", OTTER_SIM),
     TRIALS),
    ("paper map, the paper's linear model planning for the real Kingfisher",
     lambda: replace(_paper("kingfisher_paper"),
                     simulation=SimulationSettings(quadratic_damping=(16.9, 0.0, 139.0))), 0),
    # 600 m and 192 segments: closed loop 5 min an objective; its trials would take an hour
    ("Chelsea Piers, Kingfisher (no trials)",
     lambda: load_scenario(SCENARIOS / "chelsea_piers.yaml"), 0),
]


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def main() -> None:
    lines = header("Plans the real boat can follow", f"Closed loop, open loop and {TRIALS} "
                   "Monte-Carlo trials (seed 0: an unknown current up to 0.2 m/s, gusts, mass "
                   "and damping spread, start errors) on the simulated boat: the vessel's own "
                   "drag, added mass (5, 5, 1 unless stated) and 0.05 s thruster lag.")
    lines += ["| case | objective | status | cruise m/s | total s | plan's most thrust | "
              "closed loop max cross-track m | final error m | most thrust commanded | "
              "open loop max cross-track m | trials collided | trials max cross-track p95 / "
              "max m |", "|" + "---|" * 12]
    for label, make, trials in CASES:
        scenario = make()
        for r in plan(scenario, ("min_control", "min_acceleration"), simulate=True,
                      trials=trials, workers=None):
            if r.experiment is None:
                lines.append(f"| {label} | {r.objective} | {r.status} |" + " - |" * 9)
                write("drag.md", lines)
                continue
            c, o = r.experiment.closed.metrics, r.experiment.open.metrics
            t = r.experiment.trials
            if t is None:
                collided, spread = "-", "-"
            else:
                d = t.as_dict()
                collided = f"{d['collided']} of {d['runs']}"
                spread = (f"{_fmt(d['max_cross_track_m']['p95'])} / "
                          f"{_fmt(d['max_cross_track_m']['max'])}")
            lines.append(
                f"| {label} | {r.objective} | {r.status} | "
                f"{_fmt(r.problem.cruise_speed, 2)} | {_fmt(r.verification.total_time, 1)} | "
                f"{r.quality.thrust_share_max:.0%} | {_fmt(c.max_cross_track)} | "
                f"{_fmt(c.final_position_error)} | {c.max_thrust_share:.0%} | "
                f"{_fmt(o.max_cross_track)} | {collided} | {spread} |")
        write("drag.md", lines)


if __name__ == "__main__":
    main()
