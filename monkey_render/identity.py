"""A job's identity: everything that decides the bytes of its frames, and a hash of it.

Two runs with the same identity write the same bytes for the same frame index, so a frame
on disk from one can stand for the other (resume, shards, Dask). The identity holds the fully
resolved scene with each asset file replaced by the SHA-256 of its content (so an edited mesh
at the same path is a different job, and the same files under another mount point are not),
the options that change pixels or bytes, the package version and the GL renderer string.
Which frames a run renders is not part of it.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import msgspec

from monkey_render import __version__
from monkey_render.mesh import PACKAGED_MESHES
from monkey_render.scene import Scene
from monkey_render.textures import PACKAGED_TEXTURES


def file_digest(path: Path, chunk: int = 1 << 20) -> str:
    """SHA-256 hex digest of a file's content."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            h.update(block)
    return h.hexdigest()


def _asset(value: str, packaged: frozenset[str]) -> str:
    if value in packaged:
        return f"packaged:{value}"
    try:
        return f"sha256:{file_digest(Path(value))}"
    except OSError:
        return f"path:{value}"  # unreadable here: the renderer reports it


def scene_identity(scene: Scene) -> dict:
    """The scene as plain data, asset paths replaced by what the files hold."""
    data = msgspec.to_builtins(scene)
    for obj in data["objects"]:
        obj["mesh"] = _asset(obj["mesh"], PACKAGED_MESHES)
        if obj.get("texture") is not None:
            obj["texture"] = _asset(obj["texture"], PACKAGED_TEXTURES)
    sky = data.get("skybox")
    if sky and sky.get("faces"):
        sky["faces"] = [_asset(face, frozenset()) for face in sky["faces"]]
    return data


def job_identity(scene: Scene, fmt: str, alpha: bool, compression: str | int,
                 renderer: str) -> dict:
    """Everything that decides a frame's bytes (see the module docstring)."""
    identity = {"scene": scene_identity(scene), "format": fmt, "alpha": bool(alpha),
                "compression": str(compression), "version": __version__, "renderer": renderer}
    return json.loads(json.dumps(identity))  # plain JSON types, as a manifest gives it back


def identity_hash(identity: dict) -> str:
    """SHA-256 of the identity's canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _flatten(value, prefix: str = "") -> dict[str, object]:
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            out.update(_flatten(item, f"{prefix}.{key}" if prefix else key))
        return out
    if isinstance(value, list) and any(isinstance(v, (dict, list)) for v in value):
        out = {}
        for i, item in enumerate(value):
            out.update(_flatten(item, f"{prefix}[{i}]"))
        return out
    return {prefix: value}


def describe_difference(theirs: dict, ours: dict, most: int = 3) -> str:
    """``key: X there, Y here`` for the first keys whose values differ."""
    a, b = _flatten(theirs), _flatten(ours)
    keys = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    parts = [f"{k}: {json.dumps(a.get(k))} there, {json.dumps(b.get(k))} here" for k in keys[:most]]
    if len(keys) > most:
        parts.append(f"and {len(keys) - most} more")
    return "; ".join(parts) or "nothing (same identity)"
