"""Encounter situations scaled to our boats (issues 22 and 35): the 22 Imazu cases and DNV's
55 structured encounter situations, as scenario mappings ``asvtraj.load`` accepts; and a
benchmark of the planner on DNV's (``main``).

Conventions (both sets): x east, y north, metres; ``heading_deg`` anticlockwise from east;
targets named ``target1``, ``target2``, ...; own ship sails at ``cruise`` (the Kingfisher's
default, 0.74 m/s, :func:`default_cruise`); every target runs at constant velocity from t = 0.

**Imazu** (Sawada, Sato & Majima, J. Mar. Sci. Technol. 26, 2021, Table 4, after Imazu 1987):
own ship from (-R, 0) to (R, 0) heading east, R = 40 m at its cruise speed; every target runs
straight through the origin and, unmanoeuvred, reaches it when own ship does; its heading is
given clockwise (to starboard) from own ship's, and it starts R away at own ship's speed, or
0.7 R away at 0.7 x ("slow"). Targets are 4 x 1.6 m.

**DNV** (``dnv-opensource/ship-traffic-generator``, MIT; ../shared/data/dnv_situations, its
README): ``generated/traffic_situation_NN.json`` holds own ship (BASTO VI, 122 x 20 m, 10 kn,
course north) and 1-3 target ships, each as two lat/lon waypoints (start, and 30 min on) with
the leg's SOG in knots and the ship's dimensions; ``input/baseline_situation_NN_K_ts.json``
holds what was asked of each target (``desiredEncounterType``, ``beta``, ``relativeSpeed``,
``vectorTime``). The generator puts each target, unmanoeuvred, at own ship's position after
``vectorTime`` minutes (``maxMeetingDistance`` 0): every target is on a collision course.
The conversion reads the *generated* files: they are the situations as DNV fixed them (the
drawn target ship and its dimensions; its SOG capped at that ship's maximum, so a
``relativeSpeed`` of 1.7 may have become 1.5; the start rounded to 1 m), which the input
files do not determine. Positions come back through DNV's own flat-earth frame (Fossen's MSS
``llh2flat`` on WGS-84, origin own ship's start), so they are DNV's metres exactly (integers).

Scaling, one length scale and one speed scale a situation: speeds by ``cruise`` / own ship's
SOG (every target keeps its ratio to own ship's speed), lengths by ``scale`` chosen so that
own ship, on its course at cruise, is R = 40 m (Imazu's distance) from the point where it
meets its *first* target. Lengths and speeds scaled by one factor each scale every time by
one factor too, so all bearings, aspects and courses, the order and ratios of the meeting
times, and every closest approach in proportion are DNV's; the first meeting comes 54 s
after the start, as in every Imazu case, the later ones up to 2.1 R away (DNV's vector
times differ by up to 29 / 14 min within a situation). Target dimensions scale by the same
``scale`` (1:146 to 1:77 here, 122 m becoming 0.84-1.58 m) but not below
:data:`SIZE_FLOOR`, the Kingfisher's own 1.35 x 0.98 m: a target is never a smaller hull
than the boat avoiding it (DNV's 50 x 10 m ship would be 0.34-0.65 x 0.07-0.13 m). Own
ship starts at DNV's start, the origin, heading along its course, and its goal is on the
same straight line R beyond its last meeting point; the area is the box around the start,
the goal and every target's start and meeting point, :data:`MARGIN` m wider on every side.

Run: ``.venv/bin/python bench/situations.py [DATA_FOLDER]`` (the planner on all 55, one
process a case, about 3 minutes on 2 cores); it writes results/bench/situations.md (not yet
part of ``make bench``).
"""

from __future__ import annotations

import json
import math
import multiprocessing
import re
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
DNV = DATA / "dnv_situations"

R = 40.0  # m from the meeting point
SIZE = (4.0, 1.6)  # the Imazu targets' length and width, m
SLOW = 0.7
# Case: target headings (deg clockwise from own ship's), "s" = slow.
IMAZU = {1: ["180"], 2: ["-90"], 3: ["0s"], 4: ["45"], 5: ["180", "-90"], 6: ["-10", "-45"],
         7: ["0s", "-45"], 8: ["180", "90"], 9: ["-30", "-90"], 10: ["-90", "15"],
         11: ["90", "-30"], 12: ["180", "-45", "-10"], 13: ["180", "10", "45"],
         14: ["-10", "-45", "-90"], 15: ["0s", "-45", "-90"], 16: ["45s", "90", "-90"],
         17: ["0s", "10", "-45"], 18: ["-135", "-15", "-30"], 19: ["15", "-15", "-135"],
         20: ["0s", "-15", "-90"], 21: ["-15", "15", "-90"], 22: ["0s", "-45", "90"]}

KNOT = 1852.0 / 3600.0  # m/s
SIZE_FLOOR = (1.35, 0.98)  # the least length and width of a scaled DNV target, m (our hull)
MARGIN = 15.0  # m around everything, as the Imazu area's beyond start and goal
# DNV's encounter types (``desiredEncounterType``) as asvtraj's (traffic/encounters.py), and
# the abbreviations of their titles.
OURS = {"head-on": "head_on", "overtaking-give-way": "overtaking",
        "overtaking-stand-on": "overtaken", "crossing-give-way": "crossing_give_way",
        "crossing-stand-on": "crossing_stand_on"}
ABBREVIATIONS = {"HO": "head-on", "OT-GW": "overtaking-give-way",
                 "OT-SO": "overtaking-stand-on", "CR-GW": "crossing-give-way",
                 "CR-SO": "crossing-stand-on"}
CASE_TIMEOUT_S = 600.0  # a case still planning after this is stopped and said so


def imazu(case: int | None, cruise: float, under_way: bool = False) -> dict:
    """The scenario of an Imazu case (None: the same map without traffic); ``under_way``:
    own ship starts at ``cruise`` (``start.surge``), as in Imazu's problems, where it is
    already making its way, rather than from rest: a slowing is then a change of speed the
    other vessels can see (Rule 8)."""
    traffic = []
    for i, code in enumerate(IMAZU.get(case, [])):
        slow = code.endswith("s")
        clockwise = float(code.rstrip("s"))
        heading = -math.radians(clockwise)  # ours is anticlockwise from east
        reach = (SLOW if slow else 1.0) * R
        traffic.append({"name": f"target{i + 1}", "x": -reach * math.cos(heading),
                        "y": -reach * math.sin(heading),
                        "heading_deg": round(math.degrees(heading), 6),
                        "speed": (SLOW if slow else 1.0) * cruise,
                        "length": SIZE[0], "width": SIZE[1]})
    return {"name": f"imazu{case:02d}" if case else "imazu_no_traffic",
            "area": {"x": [-R - 15, R + 15], "y": [-R - 5, R + 5]},
            "start": {"x": -R, "y": 0, "heading_deg": 0,
                      **({"surge": round(cruise, 6)} if under_way and cruise > 0 else {})},
            "goal": {"x": R, "y": 0, "heading_deg": 0}, "traffic": traffic}


def default_cruise() -> float:
    """The cruise speed (m/s) asvtraj gives the default boat (the Kingfisher): 0.74."""
    import asvtraj

    scenario = asvtraj.load({"name": "cruise", "area": {"x": [0, 10], "y": [0, 10]},
                             "start": {"x": 1, "y": 1}, "goal": {"x": 9, "y": 9}})
    return scenario.optimizer.cruise(scenario.vessel)


@dataclass(frozen=True)
class Ship:
    """A ship of a DNV situation in DNV's flat-earth frame: metres east and north of own
    ship's start at t = 0, its velocity over ground (m/s), its dimensions (m)."""

    name: str
    east: float
    north: float
    v_east: float
    v_north: float
    length: float
    width: float

    @property
    def speed(self) -> float:
        return math.hypot(self.v_east, self.v_north)

    @property
    def course(self) -> float:
        """Anticlockwise from east (rad), as our headings."""
        return math.atan2(self.v_north, self.v_east)


@dataclass(frozen=True)
class Situation:
    """One DNV situation as generated, with what its input file asked of each target
    (``declared``: DNV's ``desiredEncounterType``, in the targets' order)."""

    number: int
    title: str
    own: Ship
    targets: tuple[Ship, ...]
    declared: tuple[str, ...]

    def closest(self, target: Ship) -> tuple[float, float]:
        """(distance m, time s) of the closest approach of ``target`` and own ship, neither
        manoeuvring, centre to centre."""
        r = np.array([target.east - self.own.east, target.north - self.own.north])
        w = np.array([target.v_east - self.own.v_east, target.v_north - self.own.v_north])
        t = max(0.0, -float(r @ w) / float(w @ w)) if w @ w > 0.0 else 0.0
        return float(np.hypot(*(r + t * w))), t

    @property
    def scale(self) -> float:
        """Our metres per DNV metre: own ship's distance to its first meeting becomes R."""
        first = min(self.closest(t)[1] for t in self.targets)
        return R / (self.own.speed * first)


def _flat(lat: float, lon: float, lat0: float, lon0: float) -> tuple[float, float]:
    """(east, north) m of (``lat``, ``lon``) deg in DNV's flat-earth frame at (``lat0``,
    ``lon0``): Fossen's MSS ``llh2flat`` on WGS-84 (trafficgen/marine_system_simulator.py),
    the inverse of the ``flat2llh`` that placed the ships."""
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = 2.0 * f - f * f
    phi0 = math.radians(lat0)
    r_n = a / math.sqrt(1.0 - e2 * math.sin(phi0) ** 2)
    r_m = r_n * (1.0 - e2) / (1.0 - e2 * math.sin(phi0) ** 2)
    north = (math.radians(lat) - phi0) * r_m
    east = (math.radians(lon) - math.radians(lon0)) * r_n * math.cos(phi0)
    return east, north


def _ship(record: Mapping[str, Any], name: str, origin: tuple[float, float]) -> Ship:
    first, second = (w["position"] for w in record["waypoints"][:2])
    e0, n0 = _flat(first["lat"], first["lon"], *origin)
    e1, n1 = _flat(second["lat"], second["lon"], *origin)
    speed = record["waypoints"][0]["leg"]["sog"] * KNOT
    run = math.hypot(e1 - e0, n1 - n0)
    size = record["static"]["dimensions"]
    return Ship(name, round(e0, 6), round(n0, 6), speed * (e1 - e0) / run,
                speed * (n1 - n0) / run, float(size["length"]), float(size["width"]))


def _generated(path_or_name: str | Path | int, folder: Path) -> Path:
    """The generated file of a situation given as its path (a generated or an input file)
    or by its number (``5``, ``"05"``, ``"dnv05"``, ``"traffic_situation_05"``)."""
    path = Path(str(path_or_name))
    if path.suffix == ".json" and path.is_file():
        if path.name.startswith("baseline_situation_"):
            return path.parent.parent / "generated" / \
                f"traffic_situation_{path.name.split('_')[2]}.json"
        return path
    digits = re.search(r"\d+", str(path_or_name))
    if digits is None:
        raise ValueError(f"{path_or_name!r} is neither a situation file nor a number 1-55")
    return folder / "generated" / f"traffic_situation_{int(digits.group()):02d}.json"


def read_situation(path_or_name: str | Path | int, folder: Path = DNV) -> Situation:
    """A DNV situation from its generated file (and its input file beside it, in
    ``../input``, for the declared encounter types; from the title's abbreviations when
    that is absent)."""
    path = _generated(path_or_name, Path(folder))
    data = json.loads(path.read_text())
    start = data["ownShip"]["waypoints"][0]["position"]
    origin = (start["lat"], start["lon"])
    own = _ship(data["ownShip"], "own", origin)
    records = data["targetShips"]
    numbers = [int(r["static"]["name"].rsplit("_", 1)[1]) for r in records]  # target_ship_k
    number = int(path.stem.rsplit("_", 1)[1])
    asked = sorted(path.parent.parent.glob(f"input/baseline_situation_{number:02d}_*_ts.json"))
    if asked:
        encounters = json.loads(asked[0].read_text())["encounters"]
        declared = tuple(encounters[k - 1]["desiredEncounterType"] for k in numbers)
    else:
        words = [ABBREVIATIONS[w.strip()] for w in data["title"].split(",")]
        declared = tuple(words[k - 1] for k in numbers)
    targets = tuple(_ship(r, f"target{i + 1}", origin) for i, r in enumerate(records))
    return Situation(number, data["title"], own, targets, declared)


def dnv_case(path_or_name: str | Path | int, cruise: float, folder: Path = DNV) -> dict:
    """The scenario of a DNV situation scaled to our boats (the module's docstring): a
    mapping ``asvtraj.load`` accepts, named ``dnvNN``."""
    s = read_situation(path_or_name, folder)
    scale, speed = s.scale, cruise / s.own.speed
    course = s.own.course
    last = max(s.closest(t)[1] for t in s.targets)
    reach = scale * s.own.speed * last + R
    goal = (scale * s.own.east + reach * math.cos(course),
            scale * s.own.north + reach * math.sin(course))
    traffic, points = [], [(scale * s.own.east, scale * s.own.north), goal]
    for t in s.targets:
        x, y = scale * t.east, scale * t.north
        when = s.closest(t)[1]
        points += [(x, y), (x + scale * t.v_east * when, y + scale * t.v_north * when)]
        traffic.append({"name": t.name, "x": x, "y": y,
                        "heading_deg": round(math.degrees(t.course), 6),
                        "speed": t.speed * speed,
                        "length": max(scale * t.length, SIZE_FLOOR[0]),
                        "width": max(scale * t.width, SIZE_FLOOR[1])})
    xs, ys = zip(*points, strict=True)
    heading = round(math.degrees(course), 6)
    return {"name": f"dnv{s.number:02d}",
            "area": {"x": [min(xs) - MARGIN, max(xs) + MARGIN],
                     "y": [min(ys) - MARGIN, max(ys) + MARGIN]},
            "start": {"x": points[0][0], "y": points[0][1], "heading_deg": heading},
            "goal": {"x": goal[0], "y": goal[1], "heading_deg": heading},
            "traffic": traffic}


def dnv_cases(folder: str | Path = DNV, cruise: float | None = None) -> dict[str, dict]:
    """Every DNV situation in ``folder`` (the data folder, with ``generated/`` and
    ``input/``), scaled (:func:`dnv_case`; ``cruise`` None: :func:`default_cruise`), by
    name, in order."""
    folder = Path(folder)
    files = sorted((folder / "generated").glob("traffic_situation_*.json"))
    if not files:
        raise FileNotFoundError(f"no generated/traffic_situation_*.json in {folder}")
    speed = default_cruise() if cruise is None else cruise
    cases = (dnv_case(f, speed, folder) for f in files)
    return {c["name"]: c for c in cases}


# --- the benchmark ------------------------------------------------------------------------

def _plan_case(mapping: dict, queue: multiprocessing.Queue) -> None:
    """Plan one case (min_control, one plan) and put its row's facts on ``queue``."""
    import asvtraj

    scenario = asvtraj.load(mapping)
    started = time.perf_counter()
    result = asvtraj.plan(scenario, "min_control")
    wall = time.perf_counter() - started
    s = result.summary
    queue.put({"status": str(result.status), "reason": result.reason, "wall": wall,
               "clearance": s.get("min_traffic_clearance"),
               "broken": list(s.get("colregs", {}).get("broken", [])),
               "vessels": [(v["name"], v.get("encounter"), v.get("passed"), v.get("clearance"))
                           for v in s.get("traffic", [])],
               "total_time": s.get("total_time")})


def _row(name: str, situation: Situation, mapping: dict, facts: dict | None) -> str:
    declared = ", ".join(OURS[d] for d in situation.declared)
    head = (f"| {name} | {situation.title} | 1:{1.0 / situation.scale:.0f} | "
            f"{mapping['goal']['y'] - mapping['start']['y']:.0f} |")
    if facts is None:
        return f"{head} {declared} | not finished in {CASE_TIMEOUT_S:.0f} s | - | - | - |"
    ours = [kind for _, kind, _, _ in facts["vessels"]]
    kinds = ", ".join(k if k == OURS[d] else f"**{k}** (DNV {OURS[d]})"
                      for k, d in zip(ours, situation.declared, strict=True)) or declared
    if facts["status"] != "ok":
        reason = (facts["reason"] or "").replace("|", "/")
        return f"{head} {kinds} | {facts['status']}: {reason} | - | - | {facts['wall']:.1f} |"
    sides = "; ".join(f"{n} {p}" for n, _, p, _ in facts["vessels"])
    rules = "; ".join(f"**{b}**" for b in facts["broken"]) or "kept"
    return (f"{head} {kinds} | ok | {facts['clearance']:.2f} | {rules} ({sides}) | "
            f"{facts['wall']:.1f} |")


def main(folder: Path = DNV) -> None:
    """Plan every DNV case once (min_control, no re-planning), each in a process of its own,
    and write results/bench/situations.md (rewritten after every case)."""
    sys.path.insert(0, str(Path(__file__).parent))
    from _common import header, write

    cruise = default_cruise()
    cases = dnv_cases(folder, cruise)
    lines = header("DNV's 55 encounter situations", (
        "DNV ship-traffic-generator's baseline situations (`data/baseline_situations_"
        "generated`), scaled to the Kingfisher by `bench/situations.py` (own ship at cruise "
        f"{cruise:.2f} m/s, R = {R:g} m to its first meeting, targets at least "
        f"{SIZE_FLOOR[0]} x {SIZE_FLOOR[1]} m). One plan a case, min_control, no "
        "re-planning (`asvtraj.plan(asvtraj.load(case), \"min_control\")`, a process a case, "
        "planning time as measured inside it: NLP build included). Clearance is hull to hull "
        "on the dense trajectory against each vessel's predicted hull; the safety distance is "
        "the default, own length + 1 m = 2.35 m. Encounters are asvtraj's classification "
        "(summary.json), in bold where it differs from DNV's declared type."))
    table = ["| case | DNV title | scale | route m | encounters (ours) | status | least "
             "clearance m | COLREGs (side each vessel passed) | planning s |",
             "|" + "---|" * 9]
    done: dict[str, dict | None] = {}
    for name, mapping in cases.items():
        queue: multiprocessing.Queue = multiprocessing.Queue()
        worker = multiprocessing.Process(target=_plan_case, args=(mapping, queue))
        worker.start()
        worker.join(CASE_TIMEOUT_S)
        if worker.is_alive():
            worker.terminate()
            worker.join()
            done[name] = None
        else:
            done[name] = queue.get() if not queue.empty() else \
                {"status": "crashed", "reason": f"exit code {worker.exitcode}", "wall": 0.0,
                 "vessels": [], "broken": [], "clearance": None}
        table.append(_row(name, read_situation(name, folder), mapping, done[name]))
        write("situations.md", lines + _totals(done, folder) + table)


def _totals(done: Mapping[str, dict | None], folder: Path) -> list[str]:
    """The summary lines above the table."""
    ok = {n: f for n, f in done.items() if f is not None and f["status"] == "ok"}
    failed = [n for n in done if n not in ok]
    out = [f"{len(ok)} of {len(done)} cases planned ok"
           + (f"; not ok: {', '.join(failed)}." if failed else ".")]
    if ok:
        least = min(ok, key=lambda n: ok[n]["clearance"])
        broken = [n for n, f in ok.items() if f["broken"]]
        walls = [f["wall"] for f in ok.values()]
        out += [f"Least clearance {ok[least]['clearance']:.2f} m ({least}); COLREGs broken in "
                f"{len(broken)} of {len(ok)} ({', '.join(broken) or 'none'}). Planning "
                f"{min(walls):.1f}-{max(walls):.1f} s, median {np.median(walls):.1f} s."]
    mismatched = [n for n, f in done.items() if f is not None and f["vessels"] and any(
        k != OURS[d] for (_, k, _, _), d in zip(
            f["vessels"], read_situation(n, folder).declared, strict=True))]
    out += [f"Encounters classified otherwise than DNV declares: "
            f"{', '.join(mismatched) or 'none'}.", ""]
    return out


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DNV)
