"""Reading a scenario file's YAML safely, remembering where every key was.

PyYAML's *safe* composer builds the node tree; we convert it ourselves, so only plain tags
(mapping, sequence, string, number, bool, null) are accepted and ``!!python/object`` and
friends are refused by name. Duplicate keys are errors (plain PyYAML keeps the last one
silently), an alias bomb is measured before it is expanded, and every key's line is
remembered for the messages. ``1e3`` is a number here (YAML 1.2), not the string PyYAML 1.1
makes of it.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from asvtraj.errors import Problem, ScenarioError

MAX_FILE_BYTES = 20_000_000
MAX_YAML_VALUES = 1_000_000  # after expanding aliases; a billion-laughs file is refused


class _Loader(yaml.SafeLoader):
    """Safe loader that also reads ``1e3`` and ``2.5E-4`` as numbers, as YAML 1.2 does."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)

_SCALAR_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}


class _YamlRefused(Exception):
    def __init__(self, key: str, message: str, line: int | None):
        super().__init__(message)
        self.problem = Problem(key, message, line)


def _tag(tag: str) -> str:
    return tag.replace("tag:yaml.org,2002:", "!!")


def key_path(path: tuple[str | int, ...]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _expanded_size(node: yaml.Node, memo: dict[int, int]) -> int:
    """Number of values ``node`` becomes once aliases are expanded, without expanding them."""
    if id(node) in memo:
        return memo[id(node)]
    memo[id(node)] = 1  # a cycle counts once; cycles are refused later anyway
    if isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value)
    elif isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(v, memo) for v in node.value)
    else:
        size = 1
    memo[id(node)] = min(size, 10 * MAX_YAML_VALUES)
    return memo[id(node)]


def _convert(node: yaml.Node, path: tuple[str | int, ...], loader: _Loader,
             lines: dict[str, int], active: set[int]) -> Any:
    """Plain Python (dict / tuple / scalar) from a node, refusing anything unusual."""
    line = node.start_mark.line + 1
    key = key_path(path)
    lines.setdefault(key, line)
    if id(node) in active:
        raise _YamlRefused(key, "refers to itself through a YAML alias", line)
    if isinstance(node, yaml.MappingNode):
        if node.tag != "tag:yaml.org,2002:map":
            raise _YamlRefused(key, f"tag {_tag(node.tag)!r} is not allowed in a scenario",
                              line)
        active.add(id(node))
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if not (isinstance(key_node, yaml.ScalarNode)
                    and key_node.tag == "tag:yaml.org,2002:str"):
                raise _YamlRefused(key, "keys must be plain words", key_node.start_mark.line + 1)
            name = key_node.value
            child = key_path((*path, name))
            key_line = key_node.start_mark.line + 1
            if name in out:
                raise _YamlRefused(child, f"duplicate key {name!r} (first given on line "
                                   f"{lines[child]}); keep only one", key_line)
            lines[child] = key_line
            out[name] = _convert(value_node, (*path, name), loader, lines, active)
        active.discard(id(node))
        return out
    if isinstance(node, yaml.SequenceNode):
        if node.tag != "tag:yaml.org,2002:seq":
            raise _YamlRefused(key, f"tag {_tag(node.tag)!r} is not allowed in a scenario",
                              line)
        active.add(id(node))
        items = tuple(_convert(v, (*path, i), loader, lines, active)
                      for i, v in enumerate(node.value))
        active.discard(id(node))
        return items
    if node.tag == "tag:yaml.org,2002:timestamp":  # a date (departure): kept as written
        return str(node.value)
    if node.tag not in _SCALAR_TAGS:
        raise _YamlRefused(key, f"tag {_tag(node.tag)!r} is not allowed in a scenario "
                           "(only plain numbers, strings, lists and mappings)", line)
    try:
        return loader.construct_object(node, deep=True)
    except (ValueError, OverflowError) as exc:
        raise _YamlRefused(key, f"cannot read {node.value[:40]!r} as a value ({exc})",
                           line) from None


def read_yaml(path: Path) -> tuple[Any, dict[str, int]]:
    """The file's data (dicts, tuples, scalars) and the line of every key path in it; raises
    :class:`ScenarioError` naming the file and line for anything it will not read."""
    file = str(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ScenarioError.one(file, "", f"cannot read the file ({exc.strerror})") from None
    if path.is_dir():
        raise ScenarioError.one(file, "", "is a folder; give the path of a .yaml scenario file")
    if size > MAX_FILE_BYTES:
        raise ScenarioError.one(file, "", f"file is {size} bytes; scenarios are limited to "
                                f"{MAX_FILE_BYTES} bytes")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError.one(file, "", f"is not UTF-8 text ({exc.reason} at byte "
                                f"{exc.start})") from None
    except OSError as exc:
        raise ScenarioError.one(file, "", f"cannot read the file ({exc.strerror})") from None
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        what = " ".join(s for s in (exc.context, exc.problem) if s)
        if mark is not None:
            what += f" (column {mark.column + 1})"
        if "'\\t'" in what or "\t" in what:
            what += "; YAML does not allow tabs for indentation: indent with spaces"
        raise ScenarioError.one(file, "", f"YAML syntax error: {what}", line) from None
    except yaml.YAMLError as exc:
        raise ScenarioError.one(file, "", f"YAML error: {exc}") from None
    except RecursionError:
        raise ScenarioError.one(file, "", "YAML is nested too deeply") from None
    finally:
        loader.dispose()
    if node is None:
        raise ScenarioError.one(file, "", "file is empty; a scenario needs at least the keys "
                                "name, area, start and goal")
    lines: dict[str, int] = {}
    try:
        size = _expanded_size(node, {})
        if size > MAX_YAML_VALUES:
            raise _YamlRefused("", f"expands to more than {MAX_YAML_VALUES} values through "
                               "YAML aliases (an alias bomb?); write the values out", 1)
        data = _convert(node, (), loader, lines, set())
    except _YamlRefused as exc:
        raise ScenarioError(file, exc.problem) from None
    except RecursionError:
        raise ScenarioError.one(file, "", "YAML is nested too deeply") from None
    return data, lines

