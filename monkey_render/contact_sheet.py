"""``monkey-render contact-sheet FRAMEDIR SHEET.png``: every n-th frame of a folder in one
picture, each labelled with its frame number, for READMEs, pull-request comments and review."""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from monkey_render.errors import ConfigError, ImageError

_FRAME = re.compile(r"^frame_(\d+)\.(png|exr)$")
LABEL_HEIGHT = 18


def frame_files(framedir: Path) -> list[tuple[int, Path]]:
    """(index, path) of every frame file in ``framedir``, by index."""
    if not framedir.is_dir():
        raise ImageError(f"{framedir}: not a folder of frames")
    found = []
    for path in framedir.iterdir():
        m = _FRAME.match(path.name)
        if m and path.is_file():
            found.append((int(m.group(1)), path))
    if not found:
        raise ImageError(f"{framedir}: holds no frame_NNNN.png or .exr files")
    return sorted(found)


def contact_sheet(framedir: Path, output: Path, every: int | None = None, columns: int = 6,
                  thumb_width: int = 240, most: int = 24) -> int:
    """Write the sheet (a PNG) of every ``every``-th frame (default: at most ``most``
    frames); returns how many frames it shows."""
    from PIL import Image, ImageDraw, ImageFont

    from monkey_render.assemble import _read_8bit
    from monkey_render.writers import PngWriter

    if columns < 1 or thumb_width < 16:
        raise ConfigError("contact sheet: columns must be at least 1 and the width at least 16")
    frames = frame_files(framedir)
    step = every if every is not None else max(1, math.ceil(len(frames) / most))
    if step < 1:
        raise ConfigError(f"every {step}: must be at least 1")
    chosen = frames[::step]
    first = _read_8bit(chosen[0][1], alpha=False)
    h, w = first.shape[:2]
    tw, th = thumb_width, max(1, round(thumb_width * h / w))
    cols = min(columns, len(chosen))
    rows = math.ceil(len(chosen) / cols)
    sheet = Image.new("RGB", (cols * tw, rows * (th + LABEL_HEIGHT)), (24, 24, 24))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=12)
    for i, (k, path) in enumerate(chosen):
        image = Image.fromarray(_read_8bit(path, alpha=False)).resize((tw, th), Image.Resampling.BOX)
        x, y = (i % cols) * tw, (i // cols) * (th + LABEL_HEIGHT)
        sheet.paste(image, (x, y))
        draw.text((x + 4, y + th + 2), f"frame {k}", fill=(230, 230, 230), font=font)
    writer = PngWriter("balanced")
    writer.store(writer.encode(np.asarray(sheet)), output)
    return len(chosen)
