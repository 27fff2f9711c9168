"""What a closed loop that re-plans records of each re-plan (``replans.csv``), and their
summary in ``summary.json`` (``experiment.replans``); the re-planning itself is
:mod:`asvtraj.replanning`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

REPLANS_HEADER = ("t", "trigger", "solve_s", "status", "sides", "basis", "switched", "note")


@dataclass(frozen=True)
class ReplanRecord:
    """One re-plan: when (s), why (``trigger``: period, deviation, appeared), its wall
    time (s), how it ended (a status word), the side each vessel is passed on
    ((name, port | starboard), ...), how it was made (warm | whole | stop: no safe plan, the
    boat slows and turns to starboard), the sides it switched, and a note."""

    t: float
    trigger: str
    solve_s: float
    status: str
    sides: tuple[tuple[str, str], ...]
    basis: str = "warm"
    switched: tuple[str, ...] = ()
    note: str | None = None

    def row(self) -> dict[str, object]:
        return {"t": self.t, "trigger": self.trigger, "solve_s": self.solve_s,
                "status": self.status, "sides": ";".join(f"{v}:{s}" for v, s in self.sides),
                "basis": self.basis, "switched": ";".join(self.switched),
                "note": self.note or ""}


def replan_summary(records: Sequence[ReplanRecord]) -> dict[str, object]:
    """``experiment.replans``: how many re-plans, their wall times (median, 95th percentile,
    most), how many found no safe plan (with when), and how many failed while the plan
    followed was still clear, which the boat kept (basis ``kept``)."""
    times = np.array([r.solve_s for r in records], dtype=float)
    failed = [r.t for r in records if r.status != "ok" and r.basis != "kept"]
    return {"count": len(records),
            "median_s": float(np.median(times)) if times.size else None,
            "p95_s": float(np.percentile(times, 95)) if times.size else None,
            "max_s": float(times.max()) if times.size else None,
            "failed": len(failed), "failed_at_s": failed,
            "switched_sides": sum(bool(r.switched) for r in records),
            "kept": sum(r.basis == "kept" for r in records)}
