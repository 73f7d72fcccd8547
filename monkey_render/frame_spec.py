"""Which frames a run renders: frame specs as farm users type them, and shards of them.

Grammar of ``--range SPEC`` (whitespace ignored)::

    spec  := item ("," item)*
    item  := N                 one frame
           | A "-" B           A to B inclusive, A <= B
           | A "-" B "x" S     every S-th frame from A to B (Blender's and Deadline's step)
           | A "-" B ":" S     the same
    N, A, B, S := decimal digits (S >= 1)

``1-120`` is 120 frames; ``1-120x2`` is 1, 3, ..., 119; ``3,5,10-20`` is 13 frames. Items may
come in any order but must not overlap; reversed ranges (``20-10``), empty items, negative
numbers, a step of 0 and indices above :data:`MAX_FRAME_INDEX` are refused with a
:class:`ConfigError` that names the item.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Iterator

from monkey_render.errors import ConfigError

MAX_FRAME_INDEX = 99_999_999
"""The largest frame index (frame_99999999): far beyond any video, small enough that every
counter and name stays exact."""

MAX_ITEMS = 10_000
_ITEM = re.compile(r"^(\d+)(?:-(\d+)(?:[x:](\d+))?)?$")


@dataclass(frozen=True)
class FrameSet:
    """An ordered set of frame indices, held as disjoint ``range`` objects sorted by their
    first frame (so a spec of millions of frames costs no memory). Iterates range by range:
    in ascending order unless stepped items interleave (``0-10x2,1-11x2``)."""

    ranges: tuple[range, ...]

    @classmethod
    def of(cls, indices) -> "FrameSet":
        """The set of ascending, distinct ``indices``, runs of consecutive ones as one range."""
        ranges, start, prev = [], None, None
        for k in indices:
            if start is None:
                start = prev = k
            elif k == prev + 1:
                prev = k
            else:
                ranges.append(range(start, prev + 1))
                start = prev = k
        if start is not None:
            ranges.append(range(start, prev + 1))
        return cls(tuple(ranges))

    def __iter__(self) -> Iterator[int]:
        for r in self.ranges:
            yield from r

    def __len__(self) -> int:
        return sum(len(r) for r in self.ranges)

    def __contains__(self, k: object) -> bool:
        return any(k in r for r in self.ranges)

    @property
    def first(self) -> int:
        return self.ranges[0][0]

    @property
    def last(self) -> int:
        return max(r[-1] for r in self.ranges)

    def spec(self) -> str:
        """The canonical spec text: :func:`parse_frame_spec` gives this set back."""
        items = []
        for r in self.ranges:
            if len(r) == 1:
                items.append(str(r[0]))
            elif r.step == 1:
                items.append(f"{r[0]}-{r[-1]}")
            else:
                items.append(f"{r[0]}-{r[-1]}x{r.step}")
        return ",".join(items)

    def shard(self, index: int, count: int) -> "FrameSet":
        """Part ``index`` (0-based) of ``count`` contiguous parts, as equal in size as can be:
        part i holds positions ``[i * n // count, (i + 1) * n // count)`` of the sorted frames.
        A part may be empty when there are more parts than frames."""
        if count < 1 or not 0 <= index < count:
            raise ConfigError(f"shard {index}/{count}: needs 0 <= I < N")
        n = len(self)
        begin, end = index * n // count, (index + 1) * n // count
        return self._slice(begin, end)

    def _slice(self, begin: int, end: int) -> "FrameSet":
        out, offset = [], 0
        for r in self.ranges:
            lo, hi = max(begin - offset, 0), min(end - offset, len(r))
            if lo < hi:
                out.append(r[lo:hi])
            offset += len(r)
        return FrameSet(tuple(out))

    def chunks(self, size: int) -> list["FrameSet"]:
        """Consecutive parts of at most ``size`` frames each, in order."""
        n = len(self)
        return [self._slice(i, min(i + size, n)) for i in range(0, n, size)]


def frames_from(start: int, count: int) -> FrameSet:
    """``count`` frames from index ``start`` (``--start`` and ``--frames``)."""
    if count < 1:
        raise ConfigError(f"frames {count}: must be at least 1")
    if start < 0:
        raise ConfigError(f"start {start}: must not be negative")
    if start + count - 1 > MAX_FRAME_INDEX:
        raise ConfigError(f"start {start} with frames {count}: the last index would be above "
                          f"{MAX_FRAME_INDEX}")
    return FrameSet((range(start, start + count),))


def parse_frame_spec(text: str) -> FrameSet:
    """The :class:`FrameSet` of a ``--range`` spec (grammar in the module docstring)."""
    if not text.strip():
        raise ConfigError("range '': give frames such as 1-120, 1-120x2 or 3,5,10-20")
    items = text.split(",")
    if len(items) > MAX_ITEMS:
        raise ConfigError(f"range: {len(items)} items, more than {MAX_ITEMS}; use A-B or A-BxS")
    ranges = []
    for raw in items:
        item = "".join(raw.split())
        m = _ITEM.match(item)
        if not m:
            raise ConfigError(f"range item {raw.strip()!r}: expected N, A-B, A-BxS or A-B:S "
                              "with whole numbers (no negative frames)")
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) is not None else a
        step = int(m.group(3)) if m.group(3) is not None else 1
        if b < a:
            raise ConfigError(f"range item {item!r}: reversed ({a} > {b})")
        if step < 1:
            raise ConfigError(f"range item {item!r}: the step must be at least 1")
        if b > MAX_FRAME_INDEX:
            raise ConfigError(f"range item {item!r}: frame {b} is above {MAX_FRAME_INDEX}")
        r = range(a, b + 1, step)
        ranges.append(range(r.start, r[-1] + 1, step))  # end right after the last frame
    ranges.sort(key=lambda r: r.start)
    reach = -1  # the largest index of the items before: one that starts past it cannot overlap
    for i, cur in enumerate(ranges):
        prev = None if cur.start > reach else next(
            (p for p in ranges[:i] if p[-1] >= cur.start and _overlap(p, cur)), None)
        reach = max(reach, cur[-1])
        if prev is not None:
            raise ConfigError(f"range {text.strip()!r}: frames appear twice "
                              f"({_text(prev)} and {_text(cur)} overlap)")
    return FrameSet(tuple(ranges))


def _overlap(a: range, b: range) -> bool:
    """Whether two non-empty ranges share an index: the smallest index in both progressions
    (Chinese remainder theorem; no iteration, whatever their lengths) is within both."""
    g = math.gcd(a.step, b.step)
    if (b.start - a.start) % g:
        return False
    lcm = a.step // g * b.step
    m = b.step // g
    t = (b.start - a.start) // g * pow(a.step // g, -1, m) % m if m > 1 else 0
    k = a.start + a.step * t
    lowest = max(a.start, b.start)
    if k < lowest:
        k += -(-(lowest - k) // lcm) * lcm
    return k <= min(a[-1], b[-1])


def _text(r: range) -> str:
    return FrameSet((r,)).spec()
