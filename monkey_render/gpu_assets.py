"""GL resources for meshes and textures, created once per renderer and shared by effects."""
from __future__ import annotations

import moderngl
import numpy as np

from monkey_render.mesh import MeshData, load_mesh
from monkey_render.textures import PACKAGED_TEXTURES, load_texture


class GpuMesh:
    """A mesh's vertex buffer (position, uv, normal at locations 0, 1, 2) and index buffer."""

    def __init__(self, ctx: moderngl.Context, mesh: MeshData):
        self.mesh = mesh
        self._ctx = ctx
        self.vbo = ctx.buffer(mesh.interleaved().tobytes())
        self.ibo = ctx.buffer(mesh.indices.astype("u4").tobytes())
        self._vaos: dict[int, moderngl.VertexArray] = {}

    def vao(self, program: moderngl.Program) -> moderngl.VertexArray:
        """A vertex array binding this mesh to ``program``'s active attributes (cached)."""
        key = id(program)
        if key not in self._vaos:
            names = ("VertexPosition", "VertexTexCoord", "VertexNormal")
            fmt = " ".join(f if n in program else f"{f[0]}x4" for n, f in zip(names, ("3f", "2f", "3f")))
            used = [n for n in names if n in program]
            self._vaos[key] = self._ctx.vertex_array(
                program, [(self.vbo, fmt, *used)], index_buffer=self.ibo, index_element_size=4)
        return self._vaos[key]

    def release(self) -> None:
        """Release buffers and vertex arrays; safe to call twice."""
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        self.vbo.release()
        self.ibo.release()


def upload_texture(ctx: moderngl.Context, rgba: np.ndarray, eight_bit: bool) -> moderngl.Texture:
    """A 2D texture of (h, w, 4) float32 ``rgba`` (row 0 at the top), with mipmaps, sampled
    trilinearly (LINEAR_MIPMAP_LINEAR) and REPEAT: a texture seen smaller than it is is
    filtered, not aliased in a way that differs from driver to driver.

    ``eight_bit`` stores RGBA8, as an 8-bit image file would be; otherwise RGBA32F, which keeps
    values above 1.0 from HDR files.
    """
    h, w = rgba.shape[:2]
    flipped = np.ascontiguousarray(rgba[::-1])  # OpenGL's first row is the bottom one
    if eight_bit:
        data = np.rint(np.clip(flipped, 0.0, 1.0) * 255.0).astype(np.uint8)
        tex = ctx.texture((w, h), 4, data.tobytes())
    else:
        tex = ctx.texture((w, h), 4, flipped.astype("f4").tobytes(), dtype="f4")
    tex.build_mipmaps()
    tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    tex.repeat_x = tex.repeat_y = True
    return tex


class AssetCache:
    """Meshes and textures on the GPU, keyed by their scene spec; owns them until release."""

    def __init__(self, ctx: moderngl.Context):
        self._ctx = ctx
        self._meshes: dict[str, GpuMesh] = {}
        self._textures: dict[str, moderngl.Texture] = {}

    def mesh(self, spec: str) -> GpuMesh:
        if spec not in self._meshes:
            self._meshes[spec] = GpuMesh(self._ctx, load_mesh(spec))
        return self._meshes[spec]

    def texture(self, spec: str) -> moderngl.Texture:
        if spec not in self._textures:
            self._textures[spec] = upload_texture(self._ctx, load_texture(spec),
                                                  eight_bit=spec in PACKAGED_TEXTURES)
        return self._textures[spec]

    def release(self) -> None:
        """Release every mesh and texture; safe to call twice."""
        for mesh in self._meshes.values():
            mesh.release()
        for tex in self._textures.values():
            tex.release()
        self._meshes.clear()
        self._textures.clear()
