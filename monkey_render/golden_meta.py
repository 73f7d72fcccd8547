"""``golden.json`` beside a set of golden frames: which GL driver made them.

About a fifth of the planets' pixels depend on the rasteriser's float behaviour (the report's
exact ``texCoord1 == -1`` test, docs/report-notes.md), so goldens are only byte-exact for the
driver that made them. ``compare`` and the pytest plugin read this file and say so when the
frames they are given come from another driver.
"""
from __future__ import annotations

import json
from pathlib import Path

from monkey_render import __version__

META_NAME = "golden.json"


def write_meta(folder: Path, describe: dict) -> Path:
    """Record ``GLContext.describe()``'s vendor, renderer and version in ``folder``."""
    from monkey_render.writers import atomic_write

    data = {"vendor": describe["vendor"], "renderer": describe["renderer"],
            "version": describe["version"], "monkey_render": __version__}
    path = folder / META_NAME
    text = json.dumps(data, indent=2) + "\n"
    atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    return path


def golden_renderer(folder: Path) -> str | None:
    """The GL renderer that made the goldens in ``folder``, if it says."""
    try:
        return json.loads((folder / META_NAME).read_text())["renderer"]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def actual_renderer(folder: Path) -> str | None:
    """The GL renderer of a rendered folder, from its manifests' job identity, if any."""
    from monkey_render.manifest import read_manifests

    try:
        identities = read_manifests(folder).identities
    except Exception:  # a folder without usable manifests says nothing about its driver
        return None
    renderers = {identity.get("renderer") for identity in identities.values()}
    return renderers.pop() if len(renderers) == 1 else None


def driver_note(golden: str | None, actual: str | None) -> str | None:
    """A line for the user when the two drivers are known and differ."""
    if golden and actual and golden != actual:
        return (f"the goldens were made by {golden}, the actual frames by {actual}: frames "
                "from another driver differ in the planets' speckles and edges; compare them "
                "with --profile cross-driver")
    return None
