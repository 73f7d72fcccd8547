"""The Explosion shader: triangles pushed along their face normals, in and out with time."""
from __future__ import annotations

from monkey_render.effects.base import Effect, FrameState, set_uniform


class Explode(Effect):
    name = "explode"
    default_texture = "rock"

    def __init__(self, gl, shaders, assets, obj):
        super().__init__(gl, shaders, assets, obj)
        self.program = shaders.program("explode.vert.glsl", "explode.frag.glsl", "explode.geom.glsl")

    def set_uniforms(self, frame: FrameState) -> None:
        set_uniform(self.program, "time", float(frame.c))
        set_uniform(self.program, "magnitude", float(self.obj.explode.magnitude))
