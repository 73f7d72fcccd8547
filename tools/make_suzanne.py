"""Export Blender's Suzanne (500 faces, with UVs) to monkey_render/assets/suzanne.obj.

Run with Blender as a Python module, in a throw-away virtual environment outside the
repository (the package itself never depends on bpy):

    python3 -m venv /tmp/bpyvenv && /tmp/bpyvenv/bin/pip install bpy==4.2.0
    /tmp/bpyvenv/bin/python tools/make_suzanne.py

The output is committed so that the renderer needs no network and no Blender at run time.
"""
from pathlib import Path

import bpy

OUT = Path(__file__).resolve().parent.parent / "monkey_render" / "assets" / "suzanne.obj"


def main() -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_monkey_add(size=2.0, calc_uvs=True, location=(0.0, 0.0, 0.0))
    monkey = bpy.context.active_object
    monkey.name = "Suzanne"
    bpy.ops.object.select_all(action="DESELECT")
    monkey.select_set(True)
    # Blender's default OBJ axes (forward -Z, up Y), spelled out so a newer Blender with other
    # defaults exports the same file: OpenGL's Y-up, with Suzanne's face towards +Z.
    bpy.ops.wm.obj_export(
        filepath=str(OUT),
        export_selected_objects=True,
        export_uv=True,
        export_normals=True,
        export_materials=False,
        export_triangulated_mesh=False,
        forward_axis="NEGATIVE_Z",
        up_axis="Y",
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
