"""``--shard I/N`` and ``--shard auto``: which part of the frames this process renders.

Parts are contiguous chunks of the frame set (see :meth:`FrameSet.shard`): each node's output
is then an unbroken piece of the sequence, which can be previewed or checked on its own, and
this scene's frames all cost about the same, so interleaving would balance nothing.

``auto`` reads the array index its scheduler gives each task:

- Kubernetes indexed Jobs: ``JOB_COMPLETION_INDEX``; the count is the Job's completions,
  which Kubernetes does not export: give ``--shards N`` or ``MONKEY_RENDER_SHARDS``.
- Slurm job arrays: ``SLURM_ARRAY_TASK_ID`` minus ``SLURM_ARRAY_TASK_MIN`` (``--array=1-8``
  starts at 1), of ``SLURM_ARRAY_TASK_COUNT``.
"""
from __future__ import annotations

import os
import re
from typing import Mapping

from monkey_render.errors import ConfigError

SHARDS_ENV = "MONKEY_RENDER_SHARDS"
_SHARD = re.compile(r"^\s*(\d+)\s*/\s*(\d+)\s*$")


def _int(env: Mapping[str, str], name: str) -> int:
    value = env.get(name, "")
    try:
        return int(value)
    except ValueError:
        raise ConfigError(f"{name}={value!r}: not a whole number") from None


def _checked(index: int, count: int, source: str) -> tuple[int, int]:
    if count < 1 or not 0 <= index < count:
        raise ConfigError(f"shard {index}/{count} (from {source}): needs 0 <= I < N")
    return index, count


def parse_shard(text: str | None, shards: int | None = None,
                env: Mapping[str, str] | None = None) -> tuple[int, int] | None:
    """(I, N) for ``--shard`` TEXT (``I/N`` or ``auto``), or None without one."""
    if text is None:
        return None
    env = os.environ if env is None else env
    if text.strip().lower() != "auto":
        m = _SHARD.match(text)
        if not m:
            raise ConfigError(f"shard {text!r}: give I/N (0 <= I < N, e.g. 0/4) or auto")
        return _checked(int(m.group(1)), int(m.group(2)), "--shard")
    if "JOB_COMPLETION_INDEX" in env:
        if shards is None:
            if SHARDS_ENV not in env:
                raise ConfigError("shard auto: JOB_COMPLETION_INDEX is set (a Kubernetes indexed "
                                  f"Job), but not the number of shards: give --shards N or {SHARDS_ENV}")
            shards = _int(env, SHARDS_ENV)
        return _checked(_int(env, "JOB_COMPLETION_INDEX"), shards, "JOB_COMPLETION_INDEX")
    if "SLURM_ARRAY_TASK_ID" in env:
        if "SLURM_ARRAY_TASK_COUNT" not in env:
            raise ConfigError("shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not")
        first = _int(env, "SLURM_ARRAY_TASK_MIN") if "SLURM_ARRAY_TASK_MIN" in env else 0
        return _checked(_int(env, "SLURM_ARRAY_TASK_ID") - first, _int(env, "SLURM_ARRAY_TASK_COUNT"),
                        "SLURM_ARRAY_TASK_ID")
    raise ConfigError("shard auto: neither JOB_COMPLETION_INDEX (Kubernetes) nor "
                      "SLURM_ARRAY_TASK_ID (Slurm) is set; give --shard I/N")
