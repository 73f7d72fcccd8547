"""The Explosion shader: triangles pushed along their face normals, in and out with time."""
from __future__ import annotations

from monkey_render.effects.base import Effect, FrameState


class Explode(Effect):
    name = "explode"
    default_texture = "rock"
    uniforms = ("time", "magnitude")

    def __init__(self, gl, shaders, assets, obj):
        super().__init__(gl, shaders, assets, obj)
        self.program = self.checked(
            shaders.program("explode.vert.glsl", "explode.frag.glsl", "explode.geom.glsl"))

    def set_uniforms(self, frame: FrameState) -> None:
        self.set("time", float(frame.c))
        self.set("magnitude", float(self.obj.explode.magnitude))
