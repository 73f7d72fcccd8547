"""Opening what users give us: only regular files, of bounded size, with one-line errors.

A FIFO would block a reader for ever and a character device (``/dev/zero``) never ends, so
every file the program reads (scenes, meshes, textures, sky faces, images to compare) is
checked here first.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

from monkey_render.errors import BadInputError


def check_regular_file(path: Path, what: str, error: type[BadInputError],
                       max_bytes: int | None = None) -> os.stat_result:
    """The ``stat`` of ``path`` when it is a regular file (of at most ``max_bytes``), else
    ``error`` with a message naming the path and what it should have been."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except ValueError:  # an embedded NUL byte
        raise error(f"{str(path)!r}: a file name cannot hold a NUL byte") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{path}: is a folder, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: is not a regular file (a FIFO, socket or device); give a {what}")
    if max_bytes is not None and st.st_size > max_bytes:
        raise error(f"{path}: the {what} is {st.st_size} bytes, more than the {max_bytes} allowed")
    return st
