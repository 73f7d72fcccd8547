"""Frames are written under a temporary name and renamed: a failure leaves nothing behind."""
from __future__ import annotations

import numpy as np
import pytest

from monkey_render import writers
from monkey_render.errors import OutputError


@pytest.fixture
def image():
    return np.linspace(0, 2, 8 * 6 * 4, dtype="f4").reshape(6, 8, 4)


def test_quantize_clamps_and_rounds():
    px = np.array([[[-0.5, 0.5, 1.7, 0.25]]], "f4")
    assert writers.quantize(px, alpha=False).tolist() == [[[0, 128, 255]]]
    assert writers.quantize(px, alpha=True).tolist() == [[[0, 128, 255, 64]]]


@pytest.mark.parametrize("error", [KeyboardInterrupt, OSError])
def test_interrupted_png_write_leaves_no_file(tmp_path, image, monkeypatch, error):
    from PIL import Image

    def explode(self, fh, *args, **kwargs):
        fh.write(b"\x89PNG half")
        raise error("stopped mid-write")

    monkeypatch.setattr(Image.Image, "save", explode)
    target = tmp_path / "frame_0000.png"
    with pytest.raises((KeyboardInterrupt, OutputError)):
        writers.write_png(target, image)
    assert list(tmp_path.iterdir()) == []


def test_existing_frame_is_kept_whole_until_the_new_one_is_complete(tmp_path, image, monkeypatch):
    from PIL import Image

    target = tmp_path / "frame_0000.png"
    writers.write_png(target, image)
    before = target.read_bytes()
    monkeypatch.setattr(Image.Image, "save", lambda *a, **k: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        writers.write_png(target, image * 0)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["frame_0000.png"]


def test_exr_round_trip_keeps_values_above_one(tmp_path, image):
    from monkey_render.images import read_image_with_channels

    depth = np.full((6, 8), 123.5, "f4")
    writers.write_exr(tmp_path / "f.exr", image, depth)
    pixels, names = read_image_with_channels(tmp_path / "f.exr")
    assert names == ("R", "G", "B", "A", "Z")
    np.testing.assert_allclose(pixels[..., :4], image, rtol=1e-3)
    assert pixels[..., 4].tolist() == depth.tolist()
    assert [p.name for p in tmp_path.iterdir()] == ["f.exr"]
