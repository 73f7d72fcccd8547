"""Image-diff regression: metrics, idiff-style verdicts, artifacts and reports.

``compare_paths`` compares two files or two folders; ``compare_images`` two arrays. The CLI's
``compare`` command and the pytest plugin both use these.
"""
from monkey_render.compare.metrics import PairResult, compare_images
from monkey_render.compare.pairs import compare_paths
from monkey_render.compare.thresholds import PROFILES, Thresholds, profile

__all__ = ["PROFILES", "PairResult", "Thresholds", "compare_images", "compare_paths", "profile"]
