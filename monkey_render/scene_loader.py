"""Reading scene files: TOML parsed by tomllib, validated by the msgspec schema in scene.py.

Errors name the file and the key path, e.g.
``myscene.toml: objects[2].transform.scale: expected 3 finite numbers, got 2``.
Paths inside a scene (meshes, textures, skybox faces) are resolved against the scene file's
folder here, so the rest of the program sees absolute paths or packaged names only.
"""
from __future__ import annotations

import re
import tomllib
from pathlib import Path

import msgspec

from monkey_render import resources
from monkey_render.errors import SceneError
from monkey_render.input_files import check_regular_file
from monkey_render.mesh import PACKAGED_MESHES
from monkey_render.overrides import apply_overrides
from monkey_render.scene import EFFECTS, Scene
from monkey_render.textures import PACKAGED_TEXTURES

MAX_SCENE_BYTES = 1 << 20
"""Scene files are a few kilobytes; anything past a megabyte is not one."""
_AT = re.compile(r"^(?P<msg>.*) - at `\$(?P<path>[^`]*)`$")
_REWRITES = (
    (re.compile(r"^Expected `array` of length 3, got (\d+)$"), r"expected 3 finite numbers, got \1"),
    (re.compile(r"^Expected `array` of length (\d+), got (\d+)$"), r"expected \1 values, got \2"),
    (re.compile(r"^Expected `float` [<>]= -?1e\+300$"), "expected a finite number"),
    (re.compile(r"^Object contains unknown field `(.*)`$"), r"unknown key '\1'"),
    (re.compile(r"^Expected `int` >= 1$"), "expected a positive whole number"),
)


def _friendly(message: str) -> tuple[str, str]:
    """msgspec's ``"<msg> - at `$.a.b`"`` as (``a.b``, friendlier msg)."""
    m = _AT.match(message)
    msg, path = (m.group("msg"), m.group("path").lstrip(".")) if m else (message, "")
    enum = re.match(r"^Invalid enum value (.*)$", msg)
    if enum and path.endswith("effect"):
        choices = ", ".join(repr(e) for e in EFFECTS)
        return path, f"unknown effect {enum.group(1)}: choose one of {choices}"
    for pattern, replacement in _REWRITES:
        if pattern.match(msg):
            msg = pattern.sub(replacement, msg)
            break
    if msg.startswith("Expected") or msg.startswith("Invalid"):
        msg = msg[0].lower() + msg[1:]
    return path, msg.replace("`", "")


def scene_source(spec: str) -> tuple[str, bytes, Path | None]:
    """(display name, TOML bytes, folder for relative paths) of a scene NAME or PATH.

    A NAME is a file shipped in the package's ``scenes/``; anything with a path separator or
    a ``.toml`` suffix, or an existing file, is a PATH. Packaged scenes have no folder: they
    use packaged assets only.
    """
    looks_like_path = spec.endswith(".toml") or "/" in spec or Path(spec).is_file()
    if not looks_like_path:
        packaged = resources.scene_file(spec)
        if not packaged.is_file():
            names = ", ".join(resources.scene_names())
            raise SceneError(f"unknown scene {spec!r}: give a scene file path or one of: {names}")
        return f"{spec}.toml", packaged.read_bytes(), None
    path = Path(spec)
    check_regular_file(path, "scene file", SceneError, MAX_SCENE_BYTES)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SceneError(f"{spec}: cannot read scene file: {exc.strerror or exc}") from None
    return path.name, data, path.resolve().parent


def parse_scene(data: bytes, name: str = "scene.toml", base_dir: Path | None = None,
                overrides: tuple[str, ...] | list[str] = ()) -> Scene:
    """Validate TOML ``data``, with ``--set`` ``overrides`` applied (see ``overrides``), into a
    :class:`Scene`; relative paths resolve from ``base_dir``."""
    try:
        raw = tomllib.loads(data.decode("utf-8-sig"))  # a byte-order mark is allowed
    except UnicodeDecodeError as exc:
        raise SceneError(f"{name}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{name}: invalid TOML: {exc}") from None
    except RecursionError:
        raise SceneError(f"{name}: arrays or tables nested too deeply") from None
    raw = apply_overrides(raw, overrides)
    try:
        scene = msgspec.convert(raw, Scene)
    except msgspec.ValidationError as exc:
        path, msg = _friendly(str(exc))
        raise SceneError(f"{name}: {path}: {msg}" if path else f"{name}: {msg}") from None
    return _resolve_paths(scene, base_dir)


def load_scene(spec: str, overrides: tuple[str, ...] | list[str] = ()) -> Scene:
    """The scene called ``spec`` (a packaged NAME or a PATH) with ``--set`` ``overrides``,
    validated and with paths resolved."""
    name, data, base_dir = scene_source(spec)
    return parse_scene(data, name, base_dir, overrides)


def _resolve(value: str, packaged: frozenset[str], base_dir: Path | None) -> str:
    if value in packaged:
        return value
    path = Path(value).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return str(path)


def _resolve_paths(scene: Scene, base_dir: Path | None) -> Scene:
    objects = tuple(
        msgspec.structs.replace(
            obj,
            mesh=_resolve(obj.mesh, PACKAGED_MESHES, base_dir),
            texture=None if obj.texture is None else _resolve(obj.texture, PACKAGED_TEXTURES, base_dir),
        )
        for obj in scene.objects
    )
    skybox = scene.skybox
    if skybox is not None and skybox.faces is not None:
        faces = tuple(_resolve(face, frozenset(), base_dir) for face in skybox.faces)
        skybox = msgspec.structs.replace(skybox, faces=faces)
    return msgspec.structs.replace(scene, objects=objects, skybox=skybox)
