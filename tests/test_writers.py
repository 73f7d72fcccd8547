"""Frame writers: atomic writes, and every compression choice round-trips through the readers
users have (Pillow and OpenImageIO), byte-identical between runs."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from monkey_render import writers
from monkey_render.errors import ConfigError, FrameWriteError
from monkey_render.images import read_image_with_channels
from monkey_render.targets import FrameBuffers


@pytest.fixture
def image():
    return np.linspace(0, 2, 8 * 6 * 4, dtype="f4").reshape(6, 8, 4)


@pytest.fixture(scope="module")
def frame_u8():
    """A (48, 64, 4) uint8 image with flat areas, gradients and noise, as frames have."""
    rng = np.random.default_rng(3)
    img = np.zeros((48, 64, 4), np.uint8)
    img[:, :, 0] = np.arange(64, dtype=np.uint8)[None, :] * 4
    img[10:30, 20:50] = rng.integers(0, 256, (20, 30, 4), dtype=np.uint8)
    img[..., 3] = 255
    img[0, 0, 3] = 0
    return img


def test_quantize_clamps_and_rounds():
    px = np.array([[[-0.5, 0.5, 1.7, 0.25]]], "f4")
    assert writers.quantize(px, alpha=False).tolist() == [[[0, 128, 255]]]
    assert writers.quantize(px, alpha=True).tolist() == [[[0, 128, 255, 64]]]


@pytest.mark.parametrize("error", [KeyboardInterrupt, OSError])
def test_an_interrupted_write_leaves_no_file(tmp_path, error):
    def half_then_fail(tmp):
        tmp.write_bytes(b"\x89PNG half")
        raise error(28, "No space left on device")

    target = tmp_path / "frame_0000.png"
    with pytest.raises((KeyboardInterrupt, FrameWriteError)) as info:
        writers.atomic_write(target, half_then_fail)
    assert list(tmp_path.iterdir()) == []
    if error is OSError:  # a runtime failure naming the frame, never its temporary file
        assert str(info.value) == f"{target}: cannot write frame: No space left on device"


def test_an_existing_frame_is_kept_whole_until_the_new_one_is_complete(tmp_path, image):
    target = tmp_path / "frame_0000.png"
    writers.write_image(target, image)
    before = target.read_bytes()

    def fail(tmp):
        tmp.write_bytes(b"partial")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        writers.atomic_write(target, fail)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["frame_0000.png"]


def test_exr_round_trip_keeps_values_above_one(tmp_path, image):
    depth = np.full((6, 8), 123.5, "f4")
    writers.write_image(tmp_path / "f.exr", image, depth)
    pixels, names = read_image_with_channels(tmp_path / "f.exr")
    assert names == ("R", "G", "B", "A", "Z")
    np.testing.assert_array_equal(pixels[..., :4], image.astype(np.float16).astype("f4"))
    assert pixels[..., 4].tolist() == depth.tolist()
    assert [p.name for p in tmp_path.iterdir()] == ["f.exr"]


def _bottom_up(img: np.ndarray) -> FrameBuffers:
    return FrameBuffers(np.ascontiguousarray(img[::-1]), None)


@pytest.mark.parametrize("compression", ["fast", "balanced", "small", "0", "1", "9"])
@pytest.mark.parametrize("alpha", [False, True])
def test_png_compressions_round_trip_through_pillow_and_openimageio(tmp_path, frame_u8,
                                                                     compression, alpha):
    expected = frame_u8 if alpha else frame_u8[..., :3]
    writer = writers.PngWriter(compression, alpha=alpha)
    first, second = tmp_path / "a.png", tmp_path / "b.png"
    writer.write(_bottom_up(expected), first)
    writer.write(_bottom_up(expected), second)
    assert first.read_bytes() == second.read_bytes()  # same frame, same bytes
    with Image.open(first) as img:
        assert img.format == "PNG" and img.mode == ("RGBA" if alpha else "RGB")
        assert np.array_equal(np.asarray(img), expected)
    pixels, _ = read_image_with_channels(first)
    assert np.array_equal(np.rint(pixels * 255).astype(np.uint8), expected)


def test_smaller_png_presets_write_smaller_files(tmp_path, frame_u8):
    sizes = {}
    for name in ("fast", "balanced", "small", "0"):
        writers.PngWriter(name).write(_bottom_up(frame_u8[..., :3]), tmp_path / f"{name}.png")
        sizes[name] = (tmp_path / f"{name}.png").stat().st_size
    assert sizes["0"] > sizes["fast"] > sizes["small"]
    assert sizes["balanced"] >= sizes["small"]


@pytest.mark.parametrize("compression", writers.EXR_COMPRESSIONS)
def test_exr_compressions_round_trip_through_openimageio(tmp_path, compression):
    import OpenImageIO as oiio

    rng = np.random.default_rng(5)
    color = (rng.random((40, 56, 4)) * 3).astype("f4")
    depth = rng.random((40, 56)).astype("f4")
    writer = writers.ExrWriter(near=0.01, far=1000.0, compression=compression)
    path = tmp_path / "f.exr"
    writer.write(FrameBuffers(color, depth), path)
    inp = oiio.ImageInput.open(str(path))
    assert inp.spec().get_string_attribute("compression") == compression
    inp.close()
    pixels, names = read_image_with_channels(path)
    assert names == ("R", "G", "B", "A", "Z")
    half = color[::-1].astype(np.float16).astype("f4")
    from monkey_render.transforms import linear_depth

    z = linear_depth(depth[::-1], 0.01, 1000.0)
    if compression in writers.EXR_LOSSLESS:
        assert np.array_equal(pixels[..., :4], half)
        assert np.array_equal(pixels[..., 4], z)
    else:  # lossy: close on average (this is noise, their worst case), not equal
        assert np.abs(pixels[..., :4] - half).mean() < 0.05 * np.abs(half).mean()
    again = tmp_path / "g.exr"
    writer.write(FrameBuffers(color, depth), again)
    assert path.read_bytes() == again.read_bytes()  # no time stamp in the header


@pytest.mark.parametrize("bad", ["turbo", "10", "-1", ""])
def test_bad_png_compression_is_refused(bad):
    with pytest.raises(ConfigError, match="png compression"):
        writers.PngWriter(bad)


def test_bad_exr_compression_is_refused():
    with pytest.raises(ConfigError, match="exr compression 'zstd'"):
        writers.ExrWriter(0.1, 10.0, "zstd")


def test_exr_frames_say_what_their_numbers_mean_and_are_the_same_bytes_every_run(tmp_path):
    import OpenImageIO as oiio

    from conftest import run_cli

    for run in ("a", "b"):
        proc = run_cli("--scene", "solar_system", "--size", "64x48", "--format", "exr",
                       "--frames", "2", "-q", str(tmp_path / run))
        assert proc.returncode == 0, proc.stderr
    for k in (0, 1):
        name = f"frame_{k:04d}.exr"
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    inp = oiio.ImageInput.open(str(tmp_path / "a" / "frame_0000.exr"))
    spec = inp.spec()
    inp.close()
    assert tuple(round(v, 4) for v in spec.getattribute("chromaticities")) == writers.REC709_CHROMATICITIES
    description = spec.getattribute("ImageDescription")
    assert "display-referred" in description and "straight (unassociated)" in description
    assert spec.getattribute("DateTime") is None  # no wall clock in a frame
