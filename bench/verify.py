"""Verification benchmark: the time to check a plan (``asvtraj.check.verify.verify``, and the
whole check after a solve: verify, the traffic check, the margin kept), with the dense
clearances measured all at once (``asvtraj.world.clearances``, the default) against one pose
at a time through FCL (as before issue 34), on the same plans in one process, interleaved.

Each scenario is planned once (min_control); then each way is timed ``ROUNDS`` times on a
fresh world (its caches are part of the cost). The largest difference between the two ways,
over every sample's clearance and over the verification's fields, is reported.

Run: `make bench` (or `.venv/bin/python bench/verify.py`).
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from _common import ROOT, header, write

import asvtraj
from asvtraj.backend.windows import goal_pose
from asvtraj.check.verify import verify
from asvtraj.pipeline import _check, plan
from asvtraj.world.collision import World, build_world

SCENARIOS = ("helsinki", "chelsea_traffic")
ROUNDS = 5


class OneAtATime(World):
    """The world as it answered before: one FCL query (and Python call) per pose."""

    def clearances(self, points):
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.array([self.clearance(q) for q in p])

    def hulls_nearest(self, poses, length, width):
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        found = [self.hull_nearest(q, length, width) for q in p]
        return (np.array([i for i, _ in found], dtype=np.int64),
                np.array([d for _, d in found]))


def _worlds(scenario) -> dict[str, World]:
    base = build_world(scenario)
    return {"at once": base, "one at a time": OneAtATime(base.obstacles, base.area)}


def _time(result, way: str) -> tuple[float, float, object]:
    s, p = result.scenario, result.problem
    world = _worlds(s)[way]
    started = time.perf_counter()
    check = verify(result.back.trajectory, world, s.vessel, s.limits, result.front.segments,
                   goal_pose(p), s.optimizer.model, p.environment)
    verify_s = time.perf_counter() - started
    world = _worlds(s)[way]
    started = time.perf_counter()
    _check(result.back, p, s, world, result.front, False)
    return verify_s, time.perf_counter() - started, check


def _largest_difference(a, b) -> float:
    """The largest difference between two verifications' numbers (0 when identical)."""
    out = 0.0
    for key, x in a.as_dict().items():
        y = b.as_dict()[key]
        if isinstance(x, float | int) and not isinstance(x, bool) and x is not None:
            out = max(out, abs(float(x) - float(y)) if np.isfinite(x) else 0.0)
    return out


def main() -> None:
    rows = []
    for name in SCENARIOS:
        scenario = asvtraj.load(ROOT / "scenarios" / f"{name}.yaml")
        result = plan(scenario, ("min_control",), workers=1)[0]
        assert result.ok, result.reason
        times: dict[str, list[tuple[float, float]]] = {"one at a time": [], "at once": []}
        checks = {}
        for _ in range(ROUNDS):
            for way in times:
                verify_s, check_s, checks[way] = _time(result, way)
                times[way].append((verify_s, check_s))
        _, x, _, _ = result.back.trajectory.dense(10)
        v = scenario.vessel
        worlds = _worlds(scenario)
        sample = max(float(np.max(np.abs(worlds["at once"].hull_clearances(x[:, :3], v.length,
                                                                          v.width)
                                          - worlds["one at a time"].hull_clearances(
                                              x[:, :3], v.length, v.width)))),
                     float(np.max(np.abs(worlds["at once"].clearances(x[:, :2])
                                         - worlds["one at a time"].clearances(x[:, :2])))))
        same = checks["at once"].as_dict() == checks["one at a time"].as_dict()
        med = {way: (statistics.median(t[0] for t in ts), statistics.median(t[1] for t in ts))
               for way, ts in times.items()}
        before, after = med["one at a time"], med["at once"]
        verdict = "identical" if same else \
            f"{_largest_difference(*checks.values()):.3g} m apart"
        rows.append(f"| {name} | {len(result.back.trajectory.segments)} | {len(x):,} | "
                    f"{before[0]:.2f} | {after[0]:.2f} | {before[0] / after[0]:.1f} | "
                    f"{before[1]:.2f} | {after[1]:.2f} | {before[1] / after[1]:.1f} | "
                    f"{verdict} | {sample:.1g} |")
    lines = header("Verification benchmark", f"Medians of {ROUNDS} rounds in one process, the "
                   "two ways interleaved, each on a fresh world, on one min_control plan of "
                   "each scenario.")
    lines += ["The dense clearances (ten samples an interval; the centre's distance and the "
              "hull's) measured all at once through one shapely STRtree of the obstacles' "
              "boundary segments (`asvtraj/world/clearances.py`), against one pose at a time "
              "through FCL, as before. *check* is the whole check after a solve (verify, the "
              "traffic check, the margin kept along the trajectory). *verification* compares "
              "every field of the two verifications; *samples* is the largest difference of "
              "any one sample's clearance (m).", "",
              "| scenario | segments | samples | verify s, one at a time | verify s, at once "
              "| ratio | check s, one at a time | check s, at once | ratio | verification "
              "| samples |",
              "|---|---|---|---|---|---|---|---|---|---|---|", *rows, "",
              "What is left of the verification's time is the forward simulation (CVODES, "
              "one call a segment: 0.3-0.4 s on helsinki's 501 segments) and the sampling "
              "of the trajectory (`backend/trajectory.py`, ~0.3 s)."]
    write("verify.md", lines)


if __name__ == "__main__":
    main()
