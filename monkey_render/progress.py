"""Progress that people and programs can read: a progress bar, JSON lines, or nothing.

``--progress json`` prints one JSON object per line on stderr, flushed per line::

    {"event": "start", "job": "<sha256>", "frames": 120, "to_render": 118, "skipped": 2, ...}
    {"event": "frame", "index": 7, "path": "out/frame_0007.png", "ms": 5.1, "status": "rendered"}
    {"event": "frame", "index": 8, "path": "out/frame_0008.png", "ms": 0, "status": "skipped"}
    {"event": "end", "status": "ok", "rendered": 118, "skipped": 2, "seconds": 0.81}

``status`` of the end event is ``ok``, ``failed`` or ``interrupted``; a failed run also prints
its one-line error after it.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TextIO

PROGRESS_MODES = ("auto", "bar", "json", "none")


class Progress:
    """Silent base: ``--progress none`` (and ``-q``)."""

    def start(self, job: str, frames: int, skipped: list[tuple[int, Path]], **info) -> None:
        """The run begins: ``frames`` in this run, ``skipped`` (index, path) already done."""

    def frame(self, index: int, path: Path, seconds: float) -> None:
        """Frame ``index`` is in place at ``path``, ``seconds`` after its drawing began."""

    def end(self, status: str, rendered: int, skipped: int, seconds: float, **info) -> None:
        """The run is over: ``status`` is ok, failed or interrupted."""

    def close(self) -> None:
        pass


class JsonProgress(Progress):
    def __init__(self, stream: TextIO | None = None):
        self._stream = stream if stream is not None else sys.stderr

    def _emit(self, event: str, **fields) -> None:
        self._stream.write(json.dumps({"event": event, **fields}) + "\n")
        self._stream.flush()

    def start(self, job, frames, skipped, **info):
        self._emit("start", job=job, frames=frames, to_render=frames - len(skipped),
                   skipped=len(skipped), **info)
        for index, path in skipped:
            self._emit("frame", index=index, path=str(path), ms=0, status="skipped")

    def frame(self, index, path, seconds):
        self._emit("frame", index=index, path=str(path), ms=round(1000 * seconds, 3),
                   status="rendered")

    def end(self, status, rendered, skipped, seconds, **info):
        self._emit("end", status=status, rendered=rendered, skipped=skipped,
                   seconds=round(seconds, 3), **info)


class BarProgress(Progress):
    """tqdm's bar on stderr over the frames to render: done, frames/s, ETA; skipped frames
    shown separately. ``always`` draws it even when stderr is not a terminal."""

    def __init__(self, always: bool = False):
        self._always = always
        self._bar = None

    def start(self, job, frames, skipped, **info):
        from tqdm import tqdm

        self._bar = tqdm(total=frames - len(skipped), unit="frame", file=sys.stderr,
                         leave=False, disable=None if not self._always else False,
                         desc="rendering")
        if skipped:
            self._bar.set_postfix_str(f"{len(skipped)} skipped (already done)")

    def frame(self, index, path, seconds):
        if self._bar is not None:
            self._bar.update(1)

    def close(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def make_progress(mode: str) -> Progress:
    """The reporter for ``--progress MODE``: auto (a bar on a terminal, else nothing), bar,
    json or none."""
    if mode == "json":
        return JsonProgress()
    if mode == "none":
        return Progress()
    return BarProgress(always=mode == "bar")
