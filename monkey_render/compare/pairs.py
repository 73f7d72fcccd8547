"""Matching golden and actual files (two files, or two folders by file name) and comparing them."""
from __future__ import annotations

from pathlib import Path

from monkey_render.compare.metrics import FAIL, PairResult, compare_images
from monkey_render.compare.thresholds import Thresholds
from monkey_render.errors import ImageError
from monkey_render.images import read_image_with_channels

IMAGE_SUFFIXES = (".png", ".exr")


def _images_in(folder: Path) -> dict[str, Path]:
    return {p.name: p for p in sorted(folder.iterdir())
            if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES and not p.name.startswith(".")}


def match_pairs(golden: Path, actual: Path) -> list[tuple[str, Path | None, Path | None]]:
    """(name, golden file or None, actual file or None), sorted by name.

    Raises :class:`ImageError` for missing paths, a file against a folder, or no images."""
    for label, path in (("golden", golden), ("actual", actual)):
        if not path.exists():
            raise ImageError(f"{path}: {label} path not found")
    if golden.is_dir() != actual.is_dir():
        raise ImageError(f"{golden} and {actual}: give two image files or two folders")
    if not golden.is_dir():
        return [(actual.name, golden, actual)]
    g, a = _images_in(golden), _images_in(actual)
    if not g and not a:
        raise ImageError(f"{golden} and {actual}: no PNG or EXR images in either folder")
    return [(name, g.get(name), a.get(name)) for name in sorted(set(g) | set(a))]


def compare_pair(name: str, golden: Path | None, actual: Path | None,
                 thresholds: Thresholds, flip: bool | None = None) -> PairResult:
    """Compare one pair; a side that is missing makes the pair a failure."""
    if golden is None or actual is None:
        side = "golden" if golden is None else "actual"
        return PairResult(name=name, verdict=FAIL, reasons=[f"missing on the {side} side"],
                          golden=str(golden) if golden else None,
                          actual=str(actual) if actual else None)
    g, g_channels = read_image_with_channels(golden)
    a, a_channels = read_image_with_channels(actual)
    hdr = golden.suffix.lower() == ".exr" or actual.suffix.lower() == ".exr"
    result = compare_images(name, g, g_channels, a, a_channels, thresholds, hdr=hdr, flip=flip)
    result.golden, result.actual = str(golden), str(actual)
    return result


def compare_paths(golden: Path, actual: Path, thresholds: Thresholds,
                  flip: bool | None = None) -> list[PairResult]:
    """Every pair of ``golden`` and ``actual`` (files or folders), compared. Inside folders,
    an unreadable or truncated image fails its pair and the others are still compared; two
    files named on their own that cannot be read are bad input (:class:`ImageError`)."""
    pairs = match_pairs(golden, actual)
    if not golden.is_dir():
        return [compare_pair(name, g, a, thresholds, flip) for name, g, a in pairs]
    results = []
    for name, g, a in pairs:
        try:
            results.append(compare_pair(name, g, a, thresholds, flip))
        except ImageError as exc:
            results.append(PairResult(name=name, verdict=FAIL, reasons=[str(exc)],
                                      golden=str(g) if g else None, actual=str(a) if a else None))
    return results
