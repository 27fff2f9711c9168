"""Copy the measured tables of ``results/`` into ``docs/benchmarks.md``, so the documentation
shows exactly what the last benchmark run wrote.

    python docs/bench_tables.py            # refresh docs/benchmarks.md in place
    python docs/bench_tables.py --check    # exit 1 if a copied table differs from its source

In ``docs/benchmarks.md`` a line ``<!-- table N of results/bench/NAME.md -->`` (N counts from
1) is followed by that table, copied verbatim; ``tests/test_docs.py`` runs the check.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "benchmarks.md"
MARKER = re.compile(r"^<!-- table (\d+) of (results/\S+\.md) -->$")


def tables(text: str) -> list[list[str]]:
    """The Markdown tables of ``text``, each as its lines, in order."""
    found: list[list[str]] = []
    previous = ""
    for line in text.splitlines():
        if line.startswith("|"):
            if not previous.startswith("|"):
                found.append([])
            found[-1].append(line)
        previous = line
    return found


def refresh(text: str, root: Path = ROOT) -> str:
    """``text`` with the table after every marker replaced by its source's table."""
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        out.append(lines[i])
        match = MARKER.match(lines[i])
        i += 1
        if not match:
            continue
        number, source = int(match.group(1)), match.group(2)
        found = tables((root / source).read_text(encoding="utf-8"))
        if not 1 <= number <= len(found):
            raise ValueError(f"{source} has {len(found)} tables, not {number}")
        while i < len(lines) and lines[i].startswith("|"):
            i += 1  # the old copy
        out.extend(found[number - 1])
    return "\n".join(out) + "\n"


def main(argv: list[str]) -> int:
    text = DOC.read_text(encoding="utf-8")
    fresh = refresh(text)
    if "--check" in argv:
        if fresh != text:
            print(f"{DOC}: stale; run python docs/bench_tables.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(fresh, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
