"""Effects by scene name. Adding an effect is a new module and one entry here."""
from __future__ import annotations

from monkey_render.effects.base import Effect, FrameState
from monkey_render.effects.explode import Explode
from monkey_render.effects.reflect import Reflect
from monkey_render.effects.solar_system import SolarSystem
from monkey_render.effects.textured import Textured

EFFECTS: dict[str, type[Effect]] = {cls.name: cls for cls in (SolarSystem, Explode, Reflect, Textured)}

__all__ = ["EFFECTS", "Effect", "FrameState"]
