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


class FolderLock:
    """Marks ``folder`` as being written by job ``job`` (a hash) from this host and process,
    so that a different job started into the same folder at the same time is refused rather
    than mixing its frames with ours. Runs of the *same* job (shards, a resumed run beside a
    slow one) share the folder. ``scope`` is ``frames`` for a frame folder, or a video's file
    name, so videos of different jobs can be written side by side in one folder.

    Each holder has its own lock file, ``.<scope>.monkey-render-lock.<host>-<pid>`` holding
    the job hash; a lock left by a dead process of this host is stale and removed."""

    def __init__(self, folder: Path, job: str, scope: str = "frames"):
        from monkey_render.images import temporary_name

        self.folder, self.job, self.scope = folder, job, scope
        mine = temporary_name(folder / f"{scope}.monkey-render-lock")
        self.path = mine.with_name(mine.name.removesuffix(".part"))

    def _holders(self) -> list[tuple[Path, str]]:
        prefix = f".{self.scope}.monkey-render-lock."
        found = []
        for entry in os.scandir(self.folder):
            if not entry.name.startswith(prefix) or entry.path == str(self.path):
                continue
            if is_stale_temporary(entry.name + ".part"):
                try:
                    os.unlink(entry.path)
                except FileNotFoundError:
                    pass
                continue
            try:
                found.append((Path(entry.path), Path(entry.path).read_text().strip()))
            except OSError:
                continue  # released while we looked
        return found

    def _refuse_others(self) -> None:
        for path, job in self._holders():
            if job != self.job:
                owner = path.name.rsplit(".", 1)[-1]
                raise OutputError(f"{self.folder}: another job is being written there right now "
                                  f"(host-process {owner}); wait for it to finish, or use another "
                                  "folder")

    def __enter__(self) -> "FolderLock":
        self._refuse_others()
        try:
            self.path.write_text(self.job + "\n")
        except OSError as exc:
            raise OutputError(f"{self.folder}: cannot write there: {exc.strerror or exc}") from None
        try:
            self._refuse_others()  # two jobs that started at the same instant both back off
        except OutputError:
            self.release()
            raise
        return self

    def release(self) -> None:
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass

    def __exit__(self, *exc) -> None:
        self.release()
