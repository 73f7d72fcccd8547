"""Plain diffuse texture, for props and tests."""
from __future__ import annotations

from monkey_render.effects.base import Effect


class Textured(Effect):
    name = "textured"
    default_texture = "checker"

    def __init__(self, gl, shaders, assets, obj):
        super().__init__(gl, shaders, assets, obj)
        self.program = self.checked(shaders.program("textured.vert.glsl", "textured.frag.glsl"))
