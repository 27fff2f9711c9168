"""The command-line shell: help, version, validate."""

from __future__ import annotations

from asvtraj import __version__

from .conftest import PAPER, PAPER_FIXED, SCENARIOS


def test_help_lists_the_commands(cli) -> None:
    result = cli("--help")
    assert result.exit_code == 0
    for command in ("plan", "compare", "validate"):
        assert command in result.stdout


def test_version(cli) -> None:
    result = cli("--version")
    assert result.exit_code == 0 and __version__ in result.stdout


def test_validate_describes_the_paper_scenarios(cli) -> None:
    result = cli("validate", PAPER)
    assert result.exit_code == 0, result.output
    assert "obstacles 3" in result.stdout and "cylinder r = 2 m at (13, 12)" in result.stdout
    assert "current   none" in result.stdout and "origin" not in result.stdout
    result = cli("validate", PAPER_FIXED)
    assert result.exit_code == 0 and "waypoints given: (8, 10), (10, 5), (12, 3)" in result.stdout


def test_validate_shows_what_the_plan_will_sail_in(cli) -> None:
    """The origin, the current and the wind a plan will use (issue 24)."""
    result = cli("validate", SCENARIOS / "geo_marina.yaml")
    assert result.exit_code == 0, result.output
    assert "origin    60.0000000 N, 5.0000000 E" in result.stdout
    assert "current   0.1 m/s towards 200 deg" in result.stdout and "planned for" in result.stdout
    assert "wind      none" in result.stdout


def test_plan_and_compare_show_their_options(cli) -> None:
    plan = cli("plan", "--help")
    assert plan.exit_code == 0
    for option in ("--objective", "--out", "--seed"):
        assert option in plan.stdout
    compare = cli("compare", "--help")
    for option in ("--out", "--seeds", "--workers"):
        assert option in compare.stdout
