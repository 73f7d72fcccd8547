"""Pass/fail thresholds, as OpenImageIO's idiff has them, and the named profiles.

A pair **fails** when more than ``fail_percent`` % of its pixels differ by more than ``fail``,
or any pixel differs by more than ``hard_fail``, or the FLIP mean exceeds ``flip_max`` (when
set), or a value is NaN or infinite on one side only (or differently on both). It **warns**
likewise with ``warn`` / ``warn_percent``, or when a pixel differs by more than ``hard_warn``.
A pixel's difference is the largest absolute difference over its channels (relative
difference for ``Z``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from monkey_render.errors import ConfigError


@dataclass(frozen=True)
class Thresholds:
    fail: float
    fail_percent: float
    hard_fail: float
    warn: float
    warn_percent: float
    flip_max: float | None = None
    hard_warn: float = math.inf

    def __post_init__(self) -> None:
        for name in ("fail", "fail_percent", "hard_fail", "warn", "warn_percent", "hard_warn"):
            value = getattr(self, name)
            if math.isnan(value) or value < 0:
                raise ConfigError(f"--{name.replace('_', '-')} {value}: must be a number >= 0")
        for name in ("fail_percent", "warn_percent"):
            if getattr(self, name) > 100:
                raise ConfigError(f"--{name.replace('_', '-')} {getattr(self, name)}: must be at most 100")
        if self.flip_max is not None and (math.isnan(self.flip_max) or self.flip_max < 0):
            raise ConfigError(f"--flip-max {self.flip_max}: must be a number >= 0")

    def with_overrides(self, **values) -> "Thresholds":
        """A copy with the given non-None values replaced."""
        return replace(self, **{k: v for k, v in values.items() if v is not None})


# strict: goldens made by the same driver, whose frames match them to the byte. A difference
# of one 8-bit level or more (fail = 0.5/255) counts against the frame; at most 0.01% of the
# pixels may have one (about 80 of 1024x768: stray edge pixels), and no pixel may move by more
# than a quarter of the range (hard-fail 0.25): a block of pixels turned from black to white,
# or a planet one level darker, fails. Any difference at all is a warning.
STRICT = Thresholds(fail=0.5 / 255, fail_percent=0.01, hard_fail=0.25,
                    warn=1e-6, warn_percent=0.0)

# cross-driver: a GPU's frames against goldens made on llvmpipe. Rasterisation rules, texture
# filtering precision and the report's exact "texCoord1 == -1" test (orange speckles on the
# planets on llvmpipe, none on most GPUs) differ per driver, so single pixels may differ a lot.
# What must hold is the picture as a person sees it: FLIP mean at most 0.05, and at most 3% of
# pixels off by more than 0.1.
CROSS_DRIVER = Thresholds(fail=0.1, fail_percent=3.0, hard_fail=math.inf,
                          warn=1.5 / 255, warn_percent=1.0, flip_max=0.05)

PROFILES = {"strict": STRICT, "cross-driver": CROSS_DRIVER}


def profile(name: str) -> Thresholds:
    """The thresholds of profile ``name``."""
    try:
        return PROFILES[name]
    except KeyError:
        raise ConfigError(f"unknown profile {name!r}: choose one of {', '.join(PROFILES)}") from None
