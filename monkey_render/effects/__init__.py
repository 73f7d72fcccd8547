"""Effects by scene name. Adding an effect is a new module and one line here."""
from __future__ import annotations

from monkey_render.effects.base import Effect, FrameState
from monkey_render.effects.solar_system import SolarSystem

EFFECTS: dict[str, type[Effect]] = {cls.name: cls for cls in (SolarSystem,)}

__all__ = ["EFFECTS", "Effect", "FrameState"]
