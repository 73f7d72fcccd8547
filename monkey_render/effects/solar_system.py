"""The Monkey Solar System: the report's vertex, geometry and fragment shaders."""
from __future__ import annotations

from monkey_render.effects.base import Effect, FrameState
from monkey_render.errors import LimitError
from monkey_render.gl_context import (GL_MAX_GEOMETRY_OUTPUT_VERTICES,
                                      GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS)
from monkey_render.set_system import set_system
from monkey_render.transforms import position_at

# Components the geometry shader writes per vertex: gl_Position (4) + texCoord1 (2) +
# normal1, lightDir and pos (3 each).
COMPONENTS_PER_VERTEX = 4 + 2 + 3 + 3 + 3


def max_vertices(planets: int) -> int:
    """``max_vertices`` of the geometry shader: one Sun triangle plus one per planet."""
    return 3 * (1 + planets)


def max_planets(max_output_vertices: int, max_total_components: int) -> int:
    """The most planets whose geometry output fits both GL limits."""
    vertices = min(max_output_vertices, max_total_components // COMPONENTS_PER_VERTEX)
    return vertices // 3 - 1


def check_planet_limits(planets: int, max_output_vertices: int, max_total_components: int) -> None:
    """Refuse a planet count whose geometry output the context cannot hold."""
    vertices = max_vertices(planets)
    if vertices > max_output_vertices:
        raise LimitError(
            f"planets = {planets} needs max_vertices = {vertices}, above this context's "
            f"GL_MAX_GEOMETRY_OUTPUT_VERTICES = {max_output_vertices}")
    components = vertices * COMPONENTS_PER_VERTEX
    if components > max_total_components:
        most = max_planets(max_output_vertices, max_total_components)
        raise LimitError(
            f"planets = {planets} needs {vertices} x {COMPONENTS_PER_VERTEX} = {components} "
            f"geometry output components, above this context's "
            f"GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS = {max_total_components} "
            f"(at most {most} planets here)")


class SolarSystem(Effect):
    name = "solar_system"
    default_texture = "sun"
    uniforms = ("point", "translation", "direction", "direction_invert")

    def __init__(self, gl, shaders, assets, obj):
        super().__init__(gl, shaders, assets, obj)
        params = obj.solar_system
        check_planet_limits(params.planets, gl.get_integer(GL_MAX_GEOMETRY_OUTPUT_VERTICES),
                            gl.get_integer(GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS))
        self.program = self.checked(shaders.program(
            "solar_system.vert.glsl", "solar_system.frag.glsl", "solar_system.geom.glsl",
            defines={"PLANETS": params.planets, "MAX_VERTICES": max_vertices(params.planets)}))

    def set_uniforms(self, frame: FrameState) -> None:
        params = self.obj.solar_system
        # The Sun is the mesh's position; lapsus is the frame counter (setSystem(pos, counter)).
        sun = position_at(self.obj.transform, frame.c)
        uniforms = set_system(sun, frame.c, params.orbit_radius, params.step_deg)
        self.set("point", uniforms.point)
        self.set("translation", uniforms.translation)
        self.set("direction", uniforms.direction)
        self.set("direction_invert", uniforms.direction_invert)
