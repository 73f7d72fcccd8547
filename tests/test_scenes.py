"""Scene files: bad files are refused with file and key path; paths resolve from the file."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from monkey_render.errors import SceneError
from monkey_render.renderer import Renderer
from monkey_render.scene_loader import load_scene, parse_scene
from monkey_render.targets import RGB8

from conftest import REPO, run_cli

BAD = sorted((Path(__file__).parent / "bad_scenes").glob("*.toml"))

# Every key written out by hand with the reference configuration's values.
REFERENCE_BY_HAND = """
[output]
size = [1024, 768]
background = [0.0, 0.0, 0.0]
[camera]
position = [0.0, 0.0, -5.0]
target = [0.0, 0.0, 5.0]
up = [0.0, 1.0, 0.0]
fov_y_deg = 50.704566
near = 0.01
far = 1000.0
[timeline]
start = 1.0
step = 0.02
fps = 30
[[objects]]
effect = "solar_system"
mesh = "suzanne"
texture = "sun"
[objects.transform]
position = [0.0, 0.0, 5.0]
amplitude = [0.0, 0.5, 0.0]
frequency = [1.0, 1.0, 1.0]
phase = [0.0, 0.0, 0.0]
rotation = [0.0, 0.0, 0.0]
rotation_rate = [0.0, 1.0, 0.0]
scale = [0.6, 0.6, 0.6]
[objects.solar_system]
planets = 3
orbit_radius = 3.0
step_deg = 45.0
"""


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scene_files_are_refused_with_file_and_key(path):
    expected = path.read_text().splitlines()[0].removeprefix("# expect: ")
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    assert str(info.value) == expected


def test_bad_scene_on_the_command_line_is_one_line_and_writes_nothing(tmp_path):
    proc = run_cli("--scene", str(BAD[0]), "-q", "out", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [f"monkey-render: error: {BAD[0].read_text().splitlines()[0][10:]}"]
    assert not (tmp_path / "out").exists()


def test_packaged_scenes_load():
    assert load_scene("solar_system").objects[0].solar_system.planets == 3
    effects = [o.effect for o in load_scene("coursework").objects]
    assert effects == ["solar_system", "explode", "reflect"]
    assert load_scene("coursework").skybox is not None


def test_every_default_is_the_reference_configuration(reference_scene):
    import msgspec

    minimal = parse_scene(b"[[objects]]\n")
    obj = msgspec.structs.replace(minimal.objects[0], texture="sun")  # None: the effect's own
    camera = msgspec.structs.replace(minimal.camera, forward=(0.0, 0.0, 1.0))  # None: +z
    assert minimal.camera.direction() == (0.0, 0.0, 1.0)
    assert msgspec.structs.replace(minimal, objects=(obj,), camera=camera) == reference_scene
    by_hand = parse_scene(REFERENCE_BY_HAND.encode())
    assert by_hand.objects == reference_scene.objects
    assert by_hand.camera.direction() == (0.0, 0.0, 10.0)  # target - position


def test_hand_written_scene_renders_byte_identical_to_the_packaged_one(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(REFERENCE_BY_HAND)
    for name, scene in (("mine", str(path)), ("packaged", "solar_system")):
        proc = run_cli("--scene", scene, "--frames", "2", "--start", "20", "-q", name, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    for frame in ("frame_0020.png", "frame_0021.png"):
        assert (tmp_path / "mine" / frame).read_bytes() == (tmp_path / "packaged" / frame).read_bytes()


def test_relative_paths_resolve_from_the_scene_folder_from_any_directory(tmp_path):
    import trimesh

    scene_dir = tmp_path / "project" / "scenes"
    (scene_dir / "assets").mkdir(parents=True)
    trimesh.creation.icosphere(subdivisions=2).export(scene_dir / "assets" / "ball.obj")
    checker = np.zeros((8, 8, 3), np.uint8)
    checker[::2, ::2] = 255
    Image.fromarray(checker).save(scene_dir / "assets" / "tex.png")
    for i in range(6):
        Image.new("RGB", (8, 8), (40 * i, 0, 0)).save(scene_dir / "assets" / f"sky{i}.png")
    faces = ", ".join(f'"assets/sky{i}.png"' for i in range(6))
    (scene_dir / "props.toml").write_text(f"""
[output]
size = [96, 64]
[skybox]
faces = [{faces}]
[[objects]]
effect = "textured"
mesh = "assets/ball.obj"
texture = "assets/tex.png"
""")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    proc = run_cli("--scene", "../project/scenes/props.toml", "--frames", "1", "-q", "out", cwd=elsewhere)
    assert proc.returncode == 0, proc.stderr
    assert (elsewhere / "out" / "frame_0000.png").is_file()
    scene = load_scene(str(scene_dir / "props.toml"))
    assert scene.objects[0].mesh == str(scene_dir / "assets" / "ball.obj")
    assert scene.skybox.faces[5] == str(scene_dir / "assets" / "sky5.png")
    (scene_dir / "assets" / "ball.obj").unlink()
    proc = run_cli("--scene", str(scene_dir / "props.toml"), "-q", "out2", cwd=elsewhere)
    assert proc.returncode == 2 and "ball.obj: mesh file not found" in proc.stderr
    assert not (elsewhere / "out2").exists()


COURSEWORK_GOLDEN_FRAMES = (0, 40, 80, 119)


@pytest.mark.parametrize("k", COURSEWORK_GOLDEN_FRAMES)
def test_coursework_frames_match_goldens(gl, golden_frame, k):
    with Renderer(gl, load_scene("coursework"), RGB8) as r:  # the 8-bit path of PNG frames
        actual = r.render(k).color
    golden_frame(actual, f"coursework/frame_{k:04d}.png", renderer=gl.describe()["renderer"])


def test_coursework_shows_every_effect_in_every_frame(gl):
    """Each object, drawn alone over the same sky, changes the picture in every frame."""
    import msgspec

    scene = load_scene("coursework")
    small = msgspec.structs.replace(scene, output=msgspec.structs.replace(scene.output, size=(256, 192)))
    empty = msgspec.structs.replace(small, objects=())
    with Renderer(gl, empty) as r:
        sky = r.render(0).color
    for i, obj in enumerate(small.objects):
        alone = msgspec.structs.replace(small, objects=(obj,))
        with Renderer(gl, alone) as r:
            for k in range(0, 120, 17):
                changed = np.abs(r.render(k).color[..., :3] - sky[..., :3]).max(axis=2) > 0.05
                assert changed.mean() > 0.01, f"{obj.effect} barely visible in frame {k}"


def test_the_documented_example_is_the_coursework_scene():
    text = (REPO / "docs" / "scenes.md").read_text()
    example = text.split("## A complete example", 1)[1].split("```toml", 1)[1].split("```", 1)[0]
    assert parse_scene(example.encode()) == load_scene("coursework")
