"""Output folders: created when missing and proven writable before any work starts; the
temporary files of killed runs removed."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from monkey_render.errors import OutputError
from monkey_render.images import is_stale_temporary


def prepare_outdir(outdir: Path) -> None:
    """Create ``outdir`` if needed and prove it writable; raises :class:`OutputError`."""
    if outdir.exists() and not outdir.is_dir():
        raise OutputError(f"{outdir}: exists and is not a folder")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".monkey-render-probe-", dir=outdir)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{outdir}: cannot write there: {exc.strerror or exc}") from None


def remove_stale_temporaries(outdir: Path) -> int:
    """Remove temporary files left in ``outdir`` by dead processes of this host (a ``kill -9``
    mid-write); another host's, or a live process's, are left alone. Returns how many."""
    removed = 0
    for entry in os.scandir(outdir):
        if entry.name.startswith(".") and is_stale_temporary(entry.name):
            try:
                os.unlink(entry.path)
                removed += 1
            except FileNotFoundError:
                pass
    return removed
