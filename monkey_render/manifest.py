"""The manifest of an output folder: which frames of which job are on disk, with their size and
SHA-256, so that a re-run renders only what is missing or damaged and ``verify`` can prove a
folder complete.

Each run appends to its own JSON-lines file, flushed line by line, so a ``kill -9`` loses at
most the frame in flight: ``manifest.jsonl`` for a whole run, ``manifest.shard-I-of-N.jsonl``
for shard I of N, so shards running at once on several machines never write the same file.
Readers take every ``manifest*.jsonl`` together. A run's first line describes its job::

    {"type": "job", "job": "<sha256 of the identity>", "identity": {...}, "frames": "0-119",
     "shard": "1/3" or null}

then one line per frame in place::

    {"type": "frame", "job": "<sha256>", "index": 7, "file": "frame_0007.png",
     "size": 61234, "sha256": "<hex>"}

A line that does not parse (the last one, after a kill mid-write) is ignored.
"""
from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from monkey_render.errors import OutputError
from monkey_render.frame_spec import FrameSet, parse_frame_spec
from monkey_render.identity import file_digest

MANIFEST_GLOB = "manifest*.jsonl"
_MANIFEST_NAME = re.compile(r"^manifest(\.shard-\d+-of-\d+)?\.jsonl$")


def manifest_name(shard: tuple[int, int] | None) -> str:
    """``manifest.jsonl``, or ``manifest.shard-I-of-N.jsonl`` for shard I of N."""
    return "manifest.jsonl" if shard is None else f"manifest.shard-{shard[0]}-of-{shard[1]}.jsonl"


@dataclass(frozen=True)
class FrameRecord:
    """One frame in place: its index, file name (in the output folder), size and SHA-256."""

    job: str
    index: int
    file: str
    size: int
    sha256: str

    def line(self) -> dict:
        return {"type": "frame", "job": self.job, "index": self.index, "file": self.file,
                "size": self.size, "sha256": self.sha256}


@dataclass
class ManifestState:
    """What the manifests of a folder say: each job's identity and frame specs, and the latest
    record of each (job, frame index)."""

    identities: dict[str, dict] = field(default_factory=dict)
    specs: dict[str, list[str]] = field(default_factory=dict)
    frames: dict[tuple[str, int], FrameRecord] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    unreadable_lines: int = 0

    def expected(self, job: str) -> FrameSet:
        """Every frame the runs of ``job`` set out to render (all shards' frame sets)."""
        indices: set[int] = set()
        for spec in self.specs.get(job, []):
            indices.update(parse_frame_spec(spec))
        return FrameSet.of(sorted(indices))

    def record(self, job: str, index: int) -> FrameRecord | None:
        return self.frames.get((job, index))


def read_manifests(outdir: Path) -> ManifestState:
    """Every manifest in ``outdir`` read together (an absent folder has none)."""
    state = ManifestState()
    if not outdir.is_dir():
        return state
    for path in sorted(outdir.glob(MANIFEST_GLOB)):
        if not _MANIFEST_NAME.match(path.name) or not path.is_file():
            continue
        state.files.append(path)
        try:
            text = path.read_text(encoding="utf-8", errors="replace")
        except OSError as exc:
            raise OutputError(f"{path}: cannot read the manifest: {exc.strerror or exc}") from None
        for line in text.splitlines():
            try:
                entry = json.loads(line)
                _take(state, entry)
            except (ValueError, KeyError, TypeError):
                state.unreadable_lines += 1
    return state


def _take(state: ManifestState, entry: dict) -> None:
    if entry["type"] == "job":
        job = str(entry["job"])
        state.identities[job] = dict(entry["identity"])
        state.specs.setdefault(job, []).append(str(entry["frames"]))
    elif entry["type"] == "frame":
        record = FrameRecord(str(entry["job"]), int(entry["index"]), str(entry["file"]),
                             int(entry["size"]), str(entry["sha256"]))
        if "/" in record.file or record.file.startswith("."):
            raise ValueError("a frame file must be a plain name in the folder")
        state.frames[(record.job, record.index)] = record


def check_frame(outdir: Path, record: FrameRecord) -> str | None:
    """None when the frame's file is there with the recorded size and SHA-256, else what is
    wrong with it (``missing``, ``truncated or changed: ...``, ``damaged: ...``)."""
    path = outdir / record.file
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        return "missing"
    except OSError as exc:
        return f"unreadable: {exc.strerror or exc}"
    if not path.is_file():
        return "not a file"
    if size != record.size:
        return f"truncated or changed: {size} bytes, the manifest says {record.size}"
    try:
        digest = file_digest(path)
    except OSError as exc:
        return f"unreadable: {exc.strerror or exc}"
    if digest != record.sha256:
        return "damaged: its SHA-256 differs from the manifest's"
    return None


class ManifestWriter:
    """Appends one run's lines to its manifest file, flushing each line."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self._fh = open(path, "a", encoding="utf-8")
            # A kill mid-write may have left a line without its newline: never join onto it.
            if self._fh.tell() > 0 and _last_byte(path) != b"\n":
                self._fh.write("\n")
        except OSError as exc:
            raise OutputError(f"{path}: cannot write the manifest: {exc.strerror or exc}") from None

    def job(self, job: str, identity: dict, frames: FrameSet, shard: str | None) -> None:
        self._write({"type": "job", "job": job, "identity": identity, "frames": frames.spec(),
                     "shard": shard})

    def frame(self, record: FrameRecord) -> None:
        self._write(record.line())

    def _write(self, entry: dict) -> None:
        self._fh.write(json.dumps(entry, sort_keys=True, separators=(",", ":")) + "\n")
        self._fh.flush()

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> "ManifestWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _last_byte(path: Path) -> bytes:
    with open(path, "rb") as fh:
        fh.seek(-1, os.SEEK_END)
        return fh.read(1)


def remove_manifests(state: ManifestState) -> None:
    """Delete the manifest files ``state`` was read from (``--overwrite``)."""
    for path in state.files:
        try:
            path.unlink()
        except FileNotFoundError:
            pass
        except OSError as exc:
            raise OutputError(f"{path}: cannot remove the old manifest: {exc.strerror or exc}") from None


@dataclass
class Verification:
    """The outcome of :func:`verify_outdir`: the job, how many frames it expects, and each
    frame that is not as its manifest says, as (frame file, what is wrong)."""

    job: str
    expected: int
    problems: list[tuple[str, str]]


def verify_outdir(outdir: Path) -> Verification:
    """Check every frame of the folder's job: present, with the recorded size and SHA-256.
    Raises :class:`OutputError` when there is no manifest to check against, or manifests of
    more than one job."""
    state = read_manifests(outdir)
    if not state.identities:
        raise OutputError(f"{outdir}: no manifest (manifest*.jsonl) to verify against")
    if len(state.identities) > 1:
        raise OutputError(f"{outdir}: holds manifests of {len(state.identities)} different jobs")
    job, identity = next(iter(state.identities.items()))
    expected = state.expected(job)
    problems = []
    for k in expected:
        record = state.record(job, k)
        if record is None:
            problems.append((f"frame_{k:04d}.{identity.get('format', 'png')}", "not rendered"))
            continue
        issue = check_frame(outdir, record)
        if issue is not None:
            problems.append((record.file, issue))
    return Verification(job, len(expected), problems)
