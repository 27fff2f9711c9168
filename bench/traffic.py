"""Planning among other vessels (issue 22): the 22 Imazu encounter cases scaled to our boats,
a harbour with traffic (Chelsea Piers with a ferry and a tug), a real moment in Trondheim
harbour from AIS on Kartverket's chart (where the team's data folder is present), and the
speed of a three-vessel case against the same map without traffic.

The Imazu cases are bench/situations.py's (:func:`situations.imazu`): own ship from (-R, 0)
to (R, 0) heading east, R = 40 m at its cruise speed, every target through the origin when
own ship is there, 4 x 1.6 m.

Run: `make bench` (or `.venv/bin/python bench/traffic.py`), about 8 minutes on 2 cores. The
table is rewritten after every case, so an interrupted run keeps what it measured.
"""

from __future__ import annotations

import multiprocessing
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from _common import ROOT, header, write
from situations import IMAZU, R, default_cruise, imazu

from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario, parse_scenario

SPEED_CASE = 12  # the three-vessel case timed against the map without traffic
UNDER_WAY = True  # own ship starts at its cruise speed, as in Imazu's problems
REPEATS = 5
HARBOUR_TIMEOUT_S = 900.0  # a harbour case still planning after this is stopped and said so
DATA = ROOT.parent / "shared" / "data"
CHELSEA = ROOT / "scenarios" / "chelsea_traffic.yaml"


def _path_length(r) -> float:
    _, x, _, _ = r.back.trajectory.dense(4)
    return float(np.hypot(*np.diff(x[:, :2], axis=0).T).sum())


def _timed(scenario, objectives=("min_control",)):
    started = time.perf_counter()
    results = plan(scenario, objectives, workers=None)
    return results, time.perf_counter() - started


def _verdicts(r) -> str:
    if r.traffic is None:
        return "-"
    out = []
    for p in r.traffic.passages:
        words = f"{p.vessel.name} {p.encounter.kind.replace('_', ' ')}: {p.verdict.passed}"
        out.append(words + (f", **{p.verdict.broken}**" if p.verdict.broken else ""))
    return "; ".join(out)


def _actions(r) -> tuple[int, int, str]:
    """Own ship's give-way actions (Rules 8 and 16) as sailed: how many were readily
    apparent, of how many, and the table's cell (the vessels whose action was not, and
    why)."""
    acts = [(p.vessel.name, p.action) for p in r.traffic.passages if p.action is not None]
    apparent = sum(a.apparent for _, a in acts)
    if not acts:
        return 0, 0, "-"
    missed = [f"{name}: {a.course_change_deg:.0f} deg, speed {a.speed_change:+.0%}"
              for name, a in acts if not a.apparent]
    return apparent, len(acts), f"{apparent} of {len(acts)}" + (
        f" ({'; '.join(missed)})" if missed else "")


def main() -> None:
    lines = header("Planning among other vessels", "The Kingfisher (its real drag), min_control "
                   "unless stated, one process a plan. Clearance is hull to hull, measured on "
                   "the dense trajectory against each vessel's predicted hull at the same "
                   "instant; each vessel's ship domain is kept, the default "
                   "(colregs.safety_distance: auto, at least own length + 1 m = 2.35 m).")
    cruise = default_cruise()
    (base,), base_s = _timed(parse_scenario(imazu(None, cruise, UNDER_WAY)))
    base_time, base_path = base.verification.total_time, _path_length(base)
    lines += [f"## The 22 Imazu cases (R = {R:g} m, cruise {cruise:.2f} m/s)", "",
              f"Without traffic the same map plans in {base_s:.1f} s: {base_time:.1f} s, "
              f"{base_path:.1f} m.", "",
              "| case | vessels | status | least clearance m | rules (encounter: side passed) "
              "| give-way actions apparent | time lost | path lost | planning s |",
              "|" + "---|" * 9]
    single_ok, single_lost = [], []
    three = []
    actions = [0, 0]  # apparent, of all own ship's give-way actions
    for case in IMAZU:
        scenario = parse_scenario(imazu(case, cruise, UNDER_WAY))
        (r,), wall = _timed(scenario)
        n = len(scenario.traffic)
        if not r.ok:
            lines.append(f"| {case} | {n} | {r.status} | - | {r.reason} | - | - | - | "
                         f"{wall:.1f} |")
            write("traffic.md", lines)
            continue
        lost_t = r.verification.total_time / base_time - 1.0
        lost_p = _path_length(r) / base_path - 1.0
        clearance = r.traffic.min_clearance
        apparent, acted, cell = _actions(r)
        actions[0] += apparent
        actions[1] += acted
        lines.append(f"| {case} | {n} | {r.status} | {clearance:.2f} | {_verdicts(r)} | "
                     f"{cell} | {lost_t:+.0%} | {lost_p:+.0%} | {wall:.1f} |")
        if n == 1:
            single_ok.append(lost_t <= 0.15)
            single_lost.append(lost_t)
        if n == 3:
            three.append((case, wall))
        write("traffic.md", lines)
    lines += ["", f"Own ship's give-way actions, as sailed: {actions[0]} of {actions[1]} "
              "readily apparent (at least 30 deg of course or half its speed, Woerner et al. "
              "2018; summary.json traffic[i].action)."]
    if single_lost:
        lines += [f"Single-vessel cases: time lost {min(single_lost):+.0%} to "
                  f"{max(single_lost):+.0%} ({sum(single_ok)} of {len(single_ok)} within "
                  "15 %)."]
    if three:
        walls = [w for _, w in three]
        lines += [f"Three-vessel cases: planning {min(walls):.1f}-{max(walls):.1f} s, median "
                  f"{np.median(walls):.1f} s, against {base_s:.1f} s without traffic (single "
                  "runs, the first of each shape: NLP build included; noisy)."]
        lines += _speed([case for case, _ in three], cruise)
    write("traffic.md", lines)
    _harbours(lines)


def _speed(cases: list[int], cruise: float) -> list[str]:
    """The speed goal, measured two ways: the planning alone (in this process, every NLP
    already built: medians of :data:`REPEATS` runs, each case interleaved with the map
    without traffic), for every three-vessel case; and the command as a user runs it (a fresh
    process: imports, NLP build, figures) for :data:`SPEED_CASE`."""
    without = parse_scenario(imazu(None, cruise, UNDER_WAY))
    scenarios = {case: parse_scenario(imazu(case, cruise, UNDER_WAY)) for case in cases}
    for scenario in [without, *scenarios.values()]:
        _timed(scenario)  # build every NLP first
    walls: dict[int | None, list[float]] = {case: [] for case in [None, *cases]}
    for _ in range(REPEATS):
        for case, scenario in [(None, without), *scenarios.items()]:
            walls[case].append(_timed(scenario)[1])
    base = float(np.median(walls[None]))
    ratios = {case: float(np.median(walls[case])) / base for case in cases}
    within = [case for case in cases if ratios[case] <= 3.0]
    worst = max(cases, key=ratios.get)
    out = ["", f"### Speed: three vessels against the same map without traffic ({REPEATS} runs "
           "each, interleaved, medians)", "",
           f"Planning alone (one process, every NLP already built): without traffic "
           f"{base:.2f} s; with three vessels median {np.median(list(ratios.values())):.1f}x "
           f"over the {len(cases)} cases, {len(within)} of {len(cases)} within 3x, the "
           f"slowest case {worst} ({ratios[worst]:.1f}x); case {SPEED_CASE} "
           f"{np.median(walls[SPEED_CASE]):.2f} s, {ratios[SPEED_CASE]:.1f}x.", "",
           "| case | " + " | ".join(str(c) for c in cases) + " |",
           "|---|" + "---|" * len(cases),
           "| planning s | " + " | ".join(f"{np.median(walls[c]):.2f}" for c in cases) + " |",
           "| against no traffic | " + " | ".join(f"{ratios[c]:.1f}x" for c in cases) + " |"]
    cli: dict[int | None, list[float]] = {case: [] for case in (None, SPEED_CASE)}
    with tempfile.TemporaryDirectory() as tmp:
        files = {case: Path(tmp) / f"case{case or 0}.yaml" for case in cli}
        for case, path in files.items():
            path.write_text(yaml.safe_dump(imazu(case, cruise, UNDER_WAY), sort_keys=False))
        for _ in range(REPEATS):
            for case, path in files.items():
                cli[case].append(_command("plan", str(path), "--out", str(Path(tmp) / "o")))
    a, b = np.median(cli[SPEED_CASE]), np.median(cli[None])
    out += ["", f"As a user runs it (`asvtraj plan case.yaml`, a fresh process, figures and "
            f"all): case {SPEED_CASE} {a:.1f} s against {b:.1f} s without traffic, "
            f"{a / b:.1f}x."]
    return out


def _command(*args: str) -> float:
    """Run ``asvtraj ARGS`` as a user does (a fresh process); its wall time (s)."""
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "asvtraj", *args], check=True, capture_output=True)
    return time.perf_counter() - started


def _harbours(lines: list[str]) -> None:
    lines += ["", "## Harbours", "",
              "| case | objective | status | least clearance m | rules | total s | "
              "planning s (both objectives) |", "|" + "---|" * 7]
    cases = [("Chelsea Piers, a ferry crossing the route as the boat comes up the river and a "
              "tug coming down it", CHELSEA)]
    trondheim = DATA / "ais" / "trondheim_case_C43BO.csv"
    chart = DATA / "charts" / "Trondheim.gdb"
    if trondheim.is_file() and chart.exists():
        moment = ROOT / "results" / "bench" / ".trondheim.yaml"
        moment.write_text(TRONDHEIM.format(ais=trondheim, chart=chart))
        cases.append(("Trondheim harbour, 2020-01-02 08:40 UTC from AIS, Kartverket's chart",
                      moment))
    else:
        lines.append(f"(The Trondheim moment needs {DATA}: absent here.)")
    for label, scenario_path in cases:
        queue: multiprocessing.Queue = multiprocessing.Queue()
        worker = multiprocessing.Process(target=_harbour_rows, args=(label, scenario_path,
                                                                      queue))
        worker.start()
        worker.join(HARBOUR_TIMEOUT_S)
        if worker.is_alive():
            worker.terminate()
            lines.append(f"| {label} | both | not finished in {HARBOUR_TIMEOUT_S:.0f} s | - | "
                         "- | - | - |")
        else:
            lines += queue.get()
        if scenario_path == CHELSEA:
            with tempfile.TemporaryDirectory() as tmp:
                wall = _command("plan", str(scenario_path), "--objective", "both", "--out", tmp)
            lines.append(f"| ... as a user runs it: `asvtraj plan "
                         f"{scenario_path.relative_to(ROOT)} --objective both` (figures and "
                         f"all) | both | | | | | {wall:.0f} |")
        write("traffic.md", lines)
        if scenario_path.parent != ROOT / "scenarios":  # one written for the run
            scenario_path.unlink()


def _harbour_rows(label: str, scenario_path, queue) -> None:
    """Plan one harbour case, both objectives, and put its table rows on ``queue`` (in a
    process of its own, so a case that runs too long can be stopped)."""
    scenario = load_scenario(scenario_path)
    results, wall = _timed(scenario, ("min_control", "min_acceleration"))
    rows = []
    for r in results:
        head = f"| {label} ({len(scenario.traffic)} vessels) | {r.objective} | {r.status} |"
        if not r.ok:
            rows.append(f"{head} - | {r.reason} | - | {wall:.0f} |")
            continue
        rows.append(f"{head} {r.traffic.min_clearance:.2f} | {_verdicts(r)} | "
                    f"{r.verification.total_time:.1f} | {wall:.0f} |")
    queue.put(rows)


TRONDHEIM = """name: trondheim_moment
origin: {{lat: 63.4385, lon: 10.4000}}
area: {{x: [-600, 600], y: [500, 1300]}}
start: {{x: -400, y: 800, heading_deg: 0}}
goal: {{x: 500, y: 1100, heading_deg: 30}}
departure: 2020-01-02T08:40:00Z
traffic_from: ['{ais}']
charts_from: ['{chart}']
"""


if __name__ == "__main__":
    main()
