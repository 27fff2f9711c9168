"""Bad scenario files, run through the CLI: each must exit 2, show no traceback, and name the
file, the key and (where YAML knows it) the line."""

from __future__ import annotations

import time
import tracemalloc

import pytest

from .conftest import BASE

OBST = "obstacles:\n  - {type: cuboid, center: [4.7, 8], size: [5, 4], yaw_deg: 0}\n"

TRAFFIC = "traffic:\n  - {name: ferry, x: 12, y: 5, heading_deg: 180, speed: 0.5, length: 6, " \
    "width: 2.5}\n"

# (id, file text, text the message must contain, line or None)
CASES: list[tuple[str, str, str, int | None]] = [
    ("syntax_error", "name: x\narea: {x: [0, 20], y: [0, 20]\nstart: {x: 2, y: 15}\n",
     "YAML syntax error", 3),
    ("empty_file", "", "file is empty", None),
    ("only_comments", "# nothing here\n", "file is empty", None),
    ("list_not_mapping", "- 1\n- 2\n", "expected a mapping", 1),
    ("scalar_not_mapping", "hello\n", "expected a mapping", 1),
    ("unknown_key", BASE.replace("heading_deg: 0}", "heading: 0}", 1),
     "unknown key 'heading' in start; did you mean 'heading_deg'?", 3),
    ("unknown_top_key", BASE + "obstacle: []\n", "did you mean 'obstacles'?", 5),
    ("yaw_for_heading", BASE.replace("heading_deg: 0}", "yaw: 30}", 1),
     "unknown key 'yaw' in start; did you mean 'heading_deg'?", 3),
    ("yaw_without_unit", BASE + "obstacles:\n  - {type: cuboid, center: [5, 5], size: [1, 1], "
     "yaw: 30}\n", "unknown key 'yaw' in obstacles[0]; did you mean 'yaw_deg'?", 6),
    ("misspelt_radius", BASE + "obstacles:\n  - {type: cylinder, center: [5, 5], raduis: 2}\n",
     "unknown key 'raduis' in obstacles[0]; did you mean 'radius'?", 6),
    ("tab_indent", "name: x\narea: {x: [0, 20], y: [0, 20]}\nstart:\n\tx: 2\n",
     "(column 1); YAML does not allow tabs for indentation: indent with spaces", 4),
    ("bad_polygon", BASE + "obstacles:\n  - {type: polygon, points: [[5, 5], [8, 8], [8, 5], "
     "[5, 8]]}\n", "obstacles[0].points: the edge from vertex 0 (5, 5) crosses", 6),
    ("latlon_without_origin", BASE.replace("x: 18, y: 1,", "lat: 60, lon: 5,"),
     "goal: lat/lon needs the scenario's origin", 4),
    ("both_xy_and_latlon", "origin: {lat: 60, lon: 5}\n" + BASE.replace(
        "x: 18, y: 1,", "x: 18, y: 1, lat: 60, lon: 5,"), "goal: give either x and y", 5),
    ("duplicate_key", BASE + "start: {x: 3, y: 15}\n", "duplicate key 'start'", 5),
    ("duplicate_nested_key", BASE.replace("y: 15,", "y: 15, y: 14,"), "duplicate key 'y'", 3),
    ("wrong_type", BASE.replace("x: 18", "x: east"), "goal.x: expected a number, got text", 4),
    ("bool_for_number", BASE.replace("x: 18", "x: yes"), "goal.x: expected a number", 4),
    ("nan", BASE.replace("x: 18", "x: .nan"), "goal.x: must be a finite number", 4),
    ("infinity", BASE.replace("y: 1,", "y: .inf,"), "goal.y: must be a finite number", 4),
    ("huge_number", BASE.replace("[0, 20], y", "[0, 1e308], y"), "area.x[1]: must be <=", 2),
    ("negative_radius", BASE + "obstacles: [{type: cylinder, center: [5, 5], radius: -1}]\n",
     "obstacles[0].radius: must be > 0", 5),
    ("zero_size", BASE + "obstacles:\n  - {type: cuboid, center: [5, 5], size: [0, 2]}\n",
     "obstacles[0].size[0]: must be > 0", 6),
    ("inverted_area", BASE.replace("x: [0, 20]", "x: [20, 0]"),
     "area.x: min must be less than max", 2),
    ("unknown_obstacle_type",
     BASE + OBST + "  - {type: sphere, center: [13, 12], radius: 2}\n",
     "obstacles[1]: unknown obstacle type 'sphere'; use one of: cuboid, cylinder", 7),
    ("missing_start", "name: x\narea: {x: [0, 20], y: [0, 20]}\ngoal: {x: 18, y: 1}\n",
     "missing required key 'start'", 1),
    ("start_in_obstacle", BASE.replace("x: 2, y: 15", "x: 4, y: 8") + OBST,
     "start: the hull touches obstacles[0]", 3),
    ("start_touching_obstacle", BASE.replace("x: 2, y: 15", "x: 7.8, y: 8") + OBST,
     "start: the hull touches obstacles[0]", 3),
    ("goal_outside_area", BASE.replace("x: 18, y: 1", "x: 25, y: 1"),
     "goal: (25, 1) is outside the area", 4),
    ("start_outside_area", BASE.replace("x: 2, y: 15", "x: 2, y: -3"),
     "start: (2, -3) is outside the area", 3),
    ("goal_touching_obstacle", BASE.replace("x: 18, y: 1", "x: 7.8, y: 8") + OBST,
     "goal: the hull touches obstacles[0]", 4),
    ("negative_size", BASE + "obstacles:\n  - {type: cuboid, center: [5, 5], size: [-1, 2]}\n",
     "obstacles[0].size[0]: must be > 0", 6),
    ("string_for_list", BASE.replace("x: [0, 20]", "x: '0, 20'"), "area.x: expected a list", 2),
    ("corridor_inverted", BASE + "waypoints: [[10, 8]]\ncorridors: [{x_min: 5, x_max: 1}, {}]\n",
     "corridors[0]: min must be less than max", 6),
    ("goal_hull_leaves_area", BASE.replace("x: 18, y: 1", "x: 18, y: 0.2"),
     "goal: the hull", 4),
    ("start_equals_goal", BASE.replace("x: 18, y: 1", "x: 2, y: 15"),
     "goal: is the same point as the start", 4),
    ("python_object_tag",
     BASE.replace("name: test", "name: !!python/object/apply:os.system ['echo pwned']"),
     "tag '!!python/object/apply:os.system' is not allowed", 1),
    ("bad_name", BASE.replace("name: test", "name: ../../etc"),
     "name: '../../etc' must use only lower-case letters", 1),
    ("unknown_preset", BASE + "vessel: kingfishr\n", "did you mean 'kingfisher'?", 5),
    ("unknown_objective", BASE + "objective: fastest\n", "objective: 'fastest' is not allowed",
     5),
    ("float_iterations", BASE + "planner: {iterations: 10.5}\n",
     "planner.iterations: expected a whole number", 5),
    ("point_not_pair", BASE + "waypoints: [[1, 2, 3]]\n", "waypoints[0]: expected 2 values", 5),
    ("not_utf8", "name: caf\xe9\n", "is not UTF-8", None),
    ("traffic_negative_speed", BASE + TRAFFIC.replace("speed: 0.5", "speed: -0.5"),
     "traffic[0].speed: must be >= 0", 6),
    ("traffic_zero_size", BASE + TRAFFIC.replace("length: 6", "length: 0"),
     "traffic[0].length: must be > 0", 6),
    ("traffic_on_the_start", BASE + TRAFFIC.replace("x: 12, y: 5", "x: 2.5, y: 15"),
     "traffic[0]: ferry overlaps own hull at the start", 6),
    ("traffic_track_back_in_time", BASE + "traffic:\n  - name: launch\n    length: 4\n"
     "    width: 2\n    track:\n      - {t: 0, x: 10, y: 2}\n      - {t: 30, x: 10, y: 9}\n"
     "      - {t: 20, x: 10, y: 12}\n", "traffic[0].track[2].t: 20 s does not come after", 12),
    ("traffic_track_and_position", BASE + "traffic:\n  - {name: a, x: 9, y: 9, length: 2, "
     "width: 1, track: [{t: 0, x: 1, y: 1}, {t: 9, x: 2, y: 2}]}\n",
     "traffic[0]: give either a track or a position", 6),
    ("traffic_from_without_departure", "origin: {lat: 63.44, lon: 10.4}\n" + BASE +
     "traffic_from: [ais.csv]\n", "traffic_from: needs departure", 6),
    ("bad_departure", "origin: {lat: 63.44, lon: 10.4}\n" + BASE +
     "departure: yesterday\n", "departure: not an ISO 8601 time", 6),
    ("traffic_from_missing_file", "origin: {lat: 63.44, lon: 10.4}\n" + BASE +
     "departure: 2020-01-02T08:40:00Z\ntraffic_from: [nowhere.csv]\n",
     "traffic_from[0]: ", 7),
    ("traffic_duplicate_names", BASE + TRAFFIC + TRAFFIC.replace("traffic:\n", ""),
     "two vessels are called 'ferry'", 7),
]


def _write_case(tmp_path, text: str):
    path = tmp_path / "bad.yaml"
    if text == "name: caf\xe9\n":
        path.write_bytes(b"name: caf\xe9\n")
    else:
        path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("command", ["validate", "plan"])
@pytest.mark.parametrize("text, needle, line", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_file_exits_2_with_a_precise_message(tmp_path, cli, command, text, needle,
                                                 line) -> None:
    path = _write_case(tmp_path, text)
    out = tmp_path / "out"
    result = cli(command, path, *(("--out", out) if command == "plan" else ()))
    assert result.exit_code == 2, result.output
    assert not out.exists() or not any(out.rglob("*"))  # bad input writes nothing
    err = result.stderr
    assert "Traceback" not in result.output and "Traceback" not in err
    assert str(path) in err, err
    assert needle in err, err
    if line is not None:
        assert f"{path}:{line}:" in err, err


def test_at_least_25_cases() -> None:
    assert len(CASES) >= 25


def test_missing_file_is_bad_input(tmp_path, cli) -> None:
    result = cli("validate", tmp_path / "nope.yaml")
    assert result.exit_code == 2 and "cannot read the file" in result.stderr


def test_alias_bomb_is_refused_quickly_and_lightly(tmp_path, cli) -> None:
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")  # 9^9 = 387 million values once expanded
    tracemalloc.start()
    started = time.perf_counter()
    result = cli("validate", path)
    elapsed = time.perf_counter() - started
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert elapsed < 2.0 and peak < 20_000_000
    assert result.exit_code == 2 and "alias bomb" in result.stderr


def test_self_referencing_alias_is_refused(tmp_path, cli) -> None:
    path = tmp_path / "cycle.yaml"
    path.write_text("name: &n [*n]\n")
    result = cli("validate", path)
    assert result.exit_code == 2 and "Traceback" not in result.stderr


def test_deep_nesting_is_refused(tmp_path, cli) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text("name: " + "[" * 5000 + "]" * 5000 + "\n")
    result = cli("validate", path)
    assert result.exit_code == 2 and "Traceback" not in result.stderr


def test_a_misspelt_key_is_one_problem_not_two(write, cli) -> None:
    path = write(BASE + "obstacles:\n  - {type: cylinder, center: [5, 5], raduis: 2}\n")
    result = cli("validate", path)
    assert result.exit_code == 2
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "did you mean 'radius'?" in lines[0], result.stderr


def test_angles_that_look_like_radians_are_warned_about(write, cli) -> None:
    radians = BASE.replace("heading_deg: 0}", "heading_deg: 3.14159}", 1).replace(
        "heading_deg: 0}", "heading_deg: 1.5708}", 1)
    result = cli("validate", write(radians, "radians.yaml"))
    assert result.exit_code == 0
    assert "warning:" in result.stderr and "were they written in radians?" in result.stderr
    for text in (BASE, BASE.replace("heading_deg: 0}", "heading_deg: 3.5}", 1) +
                 "limits: {yaw_rate_deg: [-30, 30]}\n"):
        result = cli("validate", write(text, "degrees.yaml"))
        assert result.exit_code == 0 and "warning" not in result.stderr, result.stderr
