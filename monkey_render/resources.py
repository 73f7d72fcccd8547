"""Package data: shaders (``glsl/``), scene files (``scenes/``) and assets.

Found through the installed package with importlib.resources, never through the checkout,
so the command works from any directory after a plain ``pip install .``.
"""
from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable

_SHADERS = "monkey_render.glsl"
_SCENES = "monkey_render.scenes"
_ASSETS = "monkey_render.assets"


def shader_file(name: str) -> Traversable:
    """The packaged shader ``glsl/<name>``."""
    return resources.files(_SHADERS) / name


def scene_file(name: str) -> Traversable:
    """The packaged scene ``scenes/<name>.toml``."""
    return resources.files(_SCENES) / f"{name}.toml"


def scene_names() -> list[str]:
    """Names of the packaged scenes, sorted."""
    return sorted(p.name[:-5] for p in resources.files(_SCENES).iterdir() if p.name.endswith(".toml"))


as_file = resources.as_file


def asset_file(name: str) -> Traversable:
    """The packaged asset ``assets/<name>``."""
    return resources.files(_ASSETS) / name
