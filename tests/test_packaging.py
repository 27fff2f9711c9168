"""What a newcomer meets before any planning: the packaging, the Makefile and the README
agree with each other (issue: newcomer frictions)."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_licence_is_stated_in_spdx_form() -> None:
    """setuptools warns at every install about the old ``{text = ...}`` table."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    requires = project["build-system"]["requires"]
    assert any(re.fullmatch(r"setuptools>=(\d+)", r) and int(r.split(">=")[1]) >= 77
               for r in requires), requires


def test_make_run_writes_beside_not_into_the_committed_reproduction() -> None:
    makefile = (ROOT / "Makefile").read_text()
    out = re.search(r"(?m)^OUT\s*\?=\s*(\S+)", makefile).group(1)
    assert not out.rstrip("/").endswith("paper") and out != "results"
    assert out == "results/run"


def test_readme_and_makefile_give_the_same_benchmark_time() -> None:
    makefile = (ROOT / "Makefile").read_text()
    readme = (ROOT / "README.md").read_text()
    minutes = re.search(r"about (\d+) minutes on 2 cores", makefile).group(1)
    assert f"`make bench` (about {minutes} minutes on 2 cores" in readme


def test_the_readme_links_the_formats_and_architecture_it_cites() -> None:
    readme = (ROOT / "README.md").read_text()
    for page in re.findall(r"\]\((docs/[^)]+)\)", readme):
        assert (ROOT / page).is_file(), page
    assert "CONTRACT.md" not in readme  # not in the repository: the docs say it themselves
