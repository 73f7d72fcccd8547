"""``monkey-render video FRAMEDIR OUTPUT``: a video of a frame folder that shards, ``--jobs``
or Dask filled, after proving the folder complete against its manifest."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from monkey_render.errors import IncompleteFramesError
from monkey_render.manifest import read_manifests, verify_outdir
from monkey_render.video import VideoWriter, video_options


def assemble_video(framedir: Path, output: Path, fmt: str, fps: float | None = None,
                   codec: str | None = None, crf: int | None = None, preset: str | None = None,
                   pix_fmt: str | None = None, alpha: bool = False, on_frame=None) -> int:
    """Encode every frame of ``framedir``'s job, in index order, into ``output``; returns the
    frame count. Refuses a folder whose frames are missing or damaged, naming them. EXR
    frames are clamped and rounded to 8 bits, as PNG frames are."""
    check = verify_outdir(framedir)
    if check.problems:
        names = ", ".join(f"{name} ({why})" for name, why in check.problems[:5])
        more = f" and {len(check.problems) - 5} more" if len(check.problems) > 5 else ""
        raise IncompleteFramesError(f"{framedir}: {len(check.problems)} of {check.expected} "
                                    f"frames are missing or damaged: {names}{more}; render "
                                    "them first (re-run the same render command)")
    state = read_manifests(framedir)
    identity = state.identities[check.job]
    scene_fps = float(identity["scene"]["timeline"]["fps"])
    options = video_options(fmt, fps or scene_fps, codec, crf, preset, pix_fmt, alpha)
    indices = list(state.expected(check.job))
    records = [state.record(check.job, k) for k in indices]
    w, h = identity["scene"]["output"]["size"]
    writer = VideoWriter(output, options, (w, h))
    try:
        for k, record in zip(indices, records):
            writer.add(_read_8bit(framedir / record.file, alpha))
            if on_frame is not None:
                on_frame(k)
        writer.close()
    except BaseException:
        writer.abort()
        raise
    return len(indices)


def _read_8bit(path: Path, alpha: bool) -> np.ndarray:
    """(h, w, 3|4) uint8 of a PNG or EXR frame."""
    if path.suffix.lower() == ".png":
        from PIL import Image

        with Image.open(path) as img:
            return np.asarray(img.convert("RGBA" if alpha else "RGB"))
    from monkey_render.images import read_image
    from monkey_render.writers import quantize

    pixels = read_image(path)
    rgba = pixels[..., :4] if pixels.shape[2] >= 4 else np.dstack(
        [pixels[..., :3], np.ones(pixels.shape[:2], "f4")])
    return quantize(rgba, alpha)
