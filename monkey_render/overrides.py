"""``--set KEY=VALUE``: scene overrides on the command line and in batch files.

KEY is a dotted path into the scene file's tables: ``camera.fov_y_deg``,
``objects.0.solar_system.planets`` (objects by index, or by their ``name`` key:
``objects.sun.transform.scale``), ``output.background``. VALUE is a TOML value (``5``,
``60.0``, ``[0, 0, 0.1]``, ``"my mesh.obj"``, ``true``); text that is not TOML is taken as a
string, so ``objects.0.mesh=box.obj`` needs no quotes. Overrides are applied to the scene
file's data before validation, so they meet the same schema and the same key-path messages
as the file itself. Missing tables are created; ``objects.N`` with N one past the last
object adds one.
"""
from __future__ import annotations

import copy
import json
import re
import tomllib

from monkey_render.errors import ConfigError

_KEY = re.compile(r"^[A-Za-z0-9_-]+(\.[A-Za-z0-9_-]+)*$")


def toml_value(value) -> str:
    """A Python value (bool, number, string, list of them) as TOML text: the other way from
    :func:`parse_value`, for overrides given as data (batch files, the Python API)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return repr(value)


def parse_value(text: str):
    """A TOML value, or the text itself when it is not one."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_override(text: str) -> tuple[list[str], object]:
    """(key path, value) of ``KEY=VALUE``."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not _KEY.match(key):
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE with a dotted KEY such as "
                          "camera.fov_y_deg=60 or objects.0.solar_system.planets=5")
    return key.split("."), parse_value(value.strip())


def _object_index(objects: list, part: str, text: str) -> int:
    if part.isdigit():
        index = int(part)
        if index > len(objects):
            raise ConfigError(f"--set {text}: objects.{index}: the scene has {len(objects)} "
                              f"object{'s' if len(objects) != 1 else ''} (0 to {len(objects) - 1}; "
                              f"{len(objects)} adds one)")
        return index
    for i, obj in enumerate(objects):
        if isinstance(obj, dict) and obj.get("name") == part:
            return i
    names = [o.get("name") for o in objects if isinstance(o, dict) and o.get("name")]
    raise ConfigError(f"--set {text}: no object is named {part!r}"
                      + (f" (names: {', '.join(names)})" if names else " (give an index)"))


def apply_overrides(raw: dict, overrides: list[str] | tuple[str, ...]) -> dict:
    """A copy of the scene file's data ``raw`` with each ``KEY=VALUE`` applied in order."""
    data = copy.deepcopy(raw)
    for text in overrides:
        path, value = parse_override(text)
        node = data
        for depth, part in enumerate(path):
            last = depth == len(path) - 1
            if isinstance(node, list):
                index = _object_index(node, part, text)
                if index == len(node):
                    node.append({})
                if last:
                    node[index] = value
                else:
                    node = node[index]
                continue
            if not isinstance(node, dict):
                where = ".".join(path[:depth])
                raise ConfigError(f"--set {text}: {where} is a value, not a table")
            if last:
                node[part] = value
            else:
                if part not in node:
                    node[part] = [{}] if part == "objects" else {}
                node = node[part]
    return data
