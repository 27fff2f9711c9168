"""The documentation says what the code does: the key reference is the schema's, the listed
defaults are the ones a scenario gets, the copied benchmark tables are their sources', and
the README's quick start and commands run as written (issue 37)."""

from __future__ import annotations

import importlib.util
import math
import re
import shlex
import typing
from pathlib import Path
from typing import Any

import click
import pytest
import typer
import yaml
from pydantic import BaseModel

import asvtraj
from asvtraj.backend.problem import DEFAULT_TIME_WEIGHT, THRUST_WEIGHT, TURN_COST_S
from asvtraj.cli import app
from asvtraj.frontend.rrtstar import default_step
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.schema import ScenarioSpec
from asvtraj.scenario.schema_doc import fill, schema_defaults
from asvtraj.scenario.vessel import PRESETS
from asvtraj.simulate.boat import SimBoat
from asvtraj.world.margins import DEFAULT_MARGIN

from .conftest import ROOT

README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
SCENARIO_DOC = ROOT / "docs" / "scenario.md"
MINIMAL = {"name": "doc", "area": {"x": [0, 20], "y": [0, 20]},
           "start": {"x": 2, "y": 10}, "goal": {"x": 18, "y": 10}}


def _blocks(path: Path, language: str) -> list[tuple[str, str]]:
    """The ``language`` code blocks of ``path``, each with the line just above it."""
    text = path.read_text(encoding="utf-8")
    pattern = rf"(?m)^([^\n]*)\n```{language}\n(.*?)^```"
    return [(m.group(1), m.group(2)) for m in re.finditer(pattern, text, flags=re.S)]


def _flat(data: Any, prefix: str = "") -> dict[str, Any]:
    """A YAML mapping as dotted paths; mappings of the schema's settings are walked into."""
    out: dict[str, Any] = {}
    sections = {p.rsplit(".", 1)[0] for p in schema_defaults() if "." in p}
    for key, value in data.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and path in sections:
            out.update(_flat(value, f"{path}."))
        else:
            out[path] = value
    return out


def _models(model: type[BaseModel] = ScenarioSpec, seen: set | None = None) -> set[type]:
    seen = set() if seen is None else seen
    if model in seen:
        return seen
    seen.add(model)
    for info in model.model_fields.values():
        for tp in _inner(info.annotation):
            _models(tp, seen)
    return seen


def _inner(tp: Any) -> list[type[BaseModel]]:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    return [m for a in typing.get_args(tp) for m in _inner(a)]


# --- the key reference -------------------------------------------------------------------

def test_the_key_reference_is_what_the_schema_writes() -> None:
    text = SCENARIO_DOC.read_text(encoding="utf-8")
    assert fill(text) == text, ("docs/scenario.md is stale: run "
                                "python -m asvtraj.scenario.schema_doc --write docs/scenario.md")
    # every key path of the schema has its row
    for path in schema_defaults():
        assert f"| `{path}` |" in text, path


def test_every_key_is_described_in_the_schema() -> None:
    missing = [f"{m.__name__}.{name}" for m in _models()
               for name, info in m.model_fields.items() if not (info.description or "").strip()]
    assert not missing, f"give these fields a description= in schema.py: {missing}"


def test_the_formats_page_names_every_key() -> None:
    """docs/formats.md's scenario table names every top-level key and every key of the
    settings mappings (thrust_reserve and settle_s among them)."""
    text = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    table = text[text.index("## Scenario file"):text.index("### GeoJSON")]
    for path in [*ScenarioSpec.model_fields, *schema_defaults()]:
        name = path.rsplit(".", 1)[-1]
        assert f"`{name}`" in table, path


# --- the documented defaults -------------------------------------------------------------

def _default_blocks() -> list[tuple[Path, bool, dict[str, Any]]]:
    found = []
    for path in [README, *DOCS]:
        for above, body in _blocks(path, "yaml"):
            if above.startswith("<!-- defaults"):
                found.append((path, "every key" in above, _flat(yaml.safe_load(body))))
            else:
                assert not re.search(r"#.*\bthe defaults\b", body), (
                    f"{path.name}: a YAML block that lists defaults needs a "
                    "<!-- defaults --> line above it, so that this test checks it")
    return found


def test_the_documented_defaults_are_the_schemas() -> None:
    blocks = _default_blocks()
    complete = [flat for _, is_all, flat in blocks if is_all]
    assert complete, "docs/scenario.md lists every optional key at its default"
    truth = schema_defaults()
    for path, is_all, flat in blocks:
        if is_all:
            assert set(flat) == set(truth), (path.name, set(flat) ^ set(truth))
        for key, value in flat.items():
            if key in truth:
                assert value == truth[key], (path.name, key, value, truth[key])


def test_a_scenario_without_the_keys_gets_those_defaults() -> None:
    """The listing against what the loader really does, not only against the schema."""
    (_, _, flat), = [b for b in _default_blocks() if b[1]]
    scenario = asvtraj.load(MINIMAL)
    assert scenario.vessel.name == flat["vessel"]
    assert list(scenario.limits.surge) == flat["limits.surge"]
    assert [math.degrees(r) for r in scenario.limits.yaw_rate] == \
        pytest.approx(flat["limits.yaw_rate_deg"])
    assert scenario.planner.goal_bias == flat["planner.goal_bias"]
    assert scenario.optimizer.intervals == flat["optimizer.intervals"]
    assert scenario.simulation.added_mass == tuple(flat["simulation.added_mass"])
    assert scenario.simulation.settle_s == flat["simulation.settle_s"]
    assert scenario.colregs.rules is flat["colregs.rules"]


def _documented(text: str, pattern: str) -> float:
    match = re.search(pattern, text)
    assert match, pattern
    return float(match.group(1))


def test_what_null_means_is_what_the_code_does() -> None:
    """Each `null` default's documented meaning, against the code that resolves it."""
    doc = SCENARIO_DOC.read_text(encoding="utf-8")
    desc = {f"{m.__name__}.{n}": i.description for m in _models()
            for n, i in m.model_fields.items()}
    # cruise_speed: null is the speed at which straight running takes 60 % of the forward
    # thrust against the drag, at most 1 m/s: 0.74 m/s for the Kingfisher.
    for name, vessel in PRESETS.items():
        loaded = asvtraj.load({**MINIMAL, "vessel": name})
        cruise = loaded.optimizer.cruise(loaded.vessel)
        xu, xuu = vessel.damping[0], vessel.quadratic_damping[0]
        force = 0.6 * 2.0 * vessel.thrust_max
        root = force / xu if xuu == 0 else (-xu + math.sqrt(xu * xu + 4 * xuu * force)) / (2 * xuu)
        assert cruise == pytest.approx(min(1.0, root), rel=1e-9)
        row = next(line for line in doc.splitlines() if line.startswith(f"| `{name}` |"))
        assert f"| {cruise:.2f} m/s |" in row
        assert f"| {vessel.length + 1.0:.2f} m |" in row  # safety_distance: null
    kingfisher = asvtraj.load(MINIMAL)
    assert f"{kingfisher.optimizer.cruise(kingfisher.vessel):.2f}" == "0.74"
    for page in (README, SCENARIO_DOC, ROOT / "docs" / "algorithms.md"):
        assert "0.74 m/s" in page.read_text(encoding="utf-8"), page.name
    assert "60%" in desc["OptimizerSpec.cruise_speed"] and \
        "1 m/s" in desc["OptimizerSpec.cruise_speed"]
    # thrust_reserve: null is 0.2 (asvtraj) or 0 (paper)
    assert kingfisher.optimizer.reserve == 0.2
    paper = asvtraj.load({**MINIMAL, "optimizer": {"formulation": "paper"}})
    assert paper.optimizer.reserve == 0.0
    assert "null: 0.2 with formulation asvtraj, 0 with paper" in \
        desc["OptimizerSpec.thrust_reserve"]
    # margin, thrust weight, turn cost, the paper's time weights
    assert f"null: {DEFAULT_MARGIN:g} m" in desc["PlannerSpec.margin"]
    assert f"null: {THRUST_WEIGHT:.2g}." in desc["OptimizerSpec.thrust_weight"]
    assert (f"null: {TURN_COST_S['min_control']:g} for min_control, "
            f"{TURN_COST_S['min_acceleration']:g} for min_acceleration") in \
        desc["OptimizerSpec.turn_cost_s"]
    assert f"null: {DEFAULT_TIME_WEIGHT['min_control']:g}" in desc["OptimizerSpec.lambda_control"]
    assert f"null: {DEFAULT_TIME_WEIGHT['min_acceleration']:g}" in \
        desc["OptimizerSpec.lambda_acceleration"]
    # step: null is a tenth of the area's diagonal (in open water)
    assert default_step(Box(0.0, 30.0, 0.0, 40.0)) == pytest.approx(5.0)
    assert "a tenth of the area's diagonal" in desc["PlannerSpec.step"]
    # simulation.quadratic_damping: null is the vessel's own, not zero
    sim = SimBoat.of(kingfisher.vessel, kingfisher.simulation, kingfisher.environment)
    assert (sim.hydro.d11_quad, sim.hydro.d22_quad, sim.hydro.d33_quad) == \
        kingfisher.vessel.quadratic_damping != (0.0, 0.0, 0.0)
    assert "null: the vessel's own" in desc["SimulationSpec.quadratic_damping"]
    # colregs.safety_distance: auto keeps at least own length + 1 m
    assert kingfisher.colregs.auto
    assert kingfisher.colregs.distance(kingfisher.vessel.length) == pytest.approx(2.35)
    assert _documented(README.read_text(encoding="utf-8"),
                       r"keeps at least (\d+\.\d+) m hull to hull") == pytest.approx(2.35)


# --- the copied benchmark tables ---------------------------------------------------------

def test_the_benchmark_tables_are_copies_of_their_sources() -> None:
    spec = importlib.util.spec_from_file_location("bench_tables", ROOT / "docs" / "bench_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    text = (ROOT / "docs" / "benchmarks.md").read_text(encoding="utf-8")
    assert text.count("<!-- table ") >= 10
    assert module.refresh(text) == text, "run python docs/bench_tables.py"


# --- the README --------------------------------------------------------------------------

def test_the_readme_is_a_short_manual_without_history() -> None:
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    assert "make run" in text and "make test" in text
    history = re.compile(r"last round|this round|\bissue \d+|\bwe now\b|\bno longer\b(?! than)|"
                         r"\bused to\b|\bbefore this\b", flags=re.I)
    for page in [README, *DOCS]:
        found = history.findall(page.read_text(encoding="utf-8"))
        assert not found, (page.name, found)
    for page in re.findall(r"\]\((docs/[^)#]+)", text):
        assert (ROOT / page).is_file(), page


def test_the_quick_start_is_the_shipped_file_and_plans_as_the_readme_says(tmp_path) -> None:
    text = README.read_text(encoding="utf-8")
    quick = text[text.index("## Quick start"):text.index("## Commands")]
    (_, body), = [b for b in _blocks(README, "yaml") if "name: quickstart" in b[1]]
    shipped = ROOT / "scenarios" / "quickstart.yaml"
    assert body == shipped.read_text(encoding="utf-8")
    result = asvtraj.plan(asvtraj.load(shipped))
    assert result.ok
    s = result.summary
    assert f"{s['total_time']:.2f}" in quick and f"{len(s['segment_times'])}" in quick
    assert f"least clearance {s['min_traffic_clearance']:.2f} m" in quick
    (launch,) = s["traffic"]
    assert launch["encounter"] == "crossing_give_way" and "crosses from starboard" in quick
    assert launch["passed"] == "port" and "passes astern" in quick  # it went behind the launch
    folder = asvtraj.write_run(result, tmp_path)
    listed = set(re.findall(r"`(\w+\.(?:csv|json|png))`", quick))
    assert listed == {p.name for p in folder.iterdir()}


def _commands() -> dict[str, click.Command]:
    group = typer.main.get_command(app)
    return dict(group.commands)


def test_every_command_example_uses_options_that_exist() -> None:
    commands = _commands()
    seen = set()
    for page in [README, *DOCS]:
        for _, body in _blocks(page, "sh"):
            for line in body.splitlines():
                line = line.split("#")[0].strip()
                if not line.startswith("asvtraj "):
                    continue
                words = shlex.split(line)[1:]
                name = words[0]
                if name.startswith("-"):
                    continue
                assert name in commands, (page.name, line)
                seen.add(name)
                options = {o for p in commands[name].params for o in p.opts + p.secondary_opts}
                for word in words[1:]:
                    if word.startswith("--"):
                        assert word.split("=")[0] in options, (page.name, line, word)
    readme_commands = {w.split()[1] for _, b in _blocks(README, "sh") for w in b.splitlines()
                       if w.startswith("asvtraj ") and not w.split()[1].startswith("-")}
    assert readme_commands == set(commands), set(commands) - readme_commands


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_every_link_between_pages_lands() -> None:
    for page in [README, *DOCS]:
        text = page.read_text(encoding="utf-8")
        for target, anchor in re.findall(r"\]\(([\w./-]*\.md)?(?:#([\w-]+))?\)", text):
            if not target and not anchor:
                continue
            linked = (page.parent / target) if target else page
            assert linked.is_file(), (page.name, target)
            if anchor:
                headings = re.findall(r"(?m)^#+ (.*)$", linked.read_text(encoding="utf-8"))
                assert anchor in {_slug(h) for h in headings}, (page.name, target, anchor)


def test_every_whole_scenario_in_the_docs_plans(tmp_path) -> None:
    """A YAML block with name, area, start and goal is a scenario a reader may copy: it
    loads, and it plans (the README's quick start is planned above)."""
    found = 0
    for page in [README, *DOCS]:
        for _, body in _blocks(page, "yaml"):
            data = yaml.safe_load(body)
            if isinstance(data, dict) and {"name", "area", "start", "goal"} <= set(data):
                path = tmp_path / f"{page.stem}_{found}.yaml"
                path.write_text(body, encoding="utf-8")
                scenario = asvtraj.load(path)  # ScenarioError if a page shows a broken one
                found += 1
                if page != README:
                    result = asvtraj.plan(scenario)
                    assert result.ok, (page.name, result.reason)
    assert found >= 2
