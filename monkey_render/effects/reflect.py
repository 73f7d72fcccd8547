"""The Reflection shader: a mirror of the skybox along reflect(I, N) in world space."""
from __future__ import annotations

from monkey_render.effects.base import Effect


class Reflect(Effect):
    name = "reflect"

    def __init__(self, gl, shaders, assets, obj):
        super().__init__(gl, shaders, assets, obj)
        self.program = self.checked(shaders.program("reflect.vert.glsl", "reflect.frag.glsl"))
