"""Output folders: created when missing and proven writable before any work starts."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from monkey_render.errors import OutputError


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
