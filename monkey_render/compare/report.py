"""report.html (self-contained, opens from the file system), report.json and junit.xml."""
from __future__ import annotations

import html
import json
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from urllib.parse import quote

from monkey_render.compare.metrics import FAIL, PASS, WARN, PairResult
from monkey_render.images import commit, temporary_name

_ORDER = {FAIL: 0, WARN: 1, PASS: 2}

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; width: 100%; }
td, th { border-bottom: 1px solid #ddd; padding: 6px; vertical-align: top; text-align: left; }
.FAIL { color: #fff; background: #c0392b; } .WARN { background: #f1c40f; } .PASS { background: #2ecc71; }
.verdict { font-weight: bold; padding: 2px 8px; border-radius: 4px; }
img { width: 160px; image-rendering: pixelated; border: 1px solid #ccc; }
.metrics td { border: none; padding: 1px 6px; font-size: 90%; }
.bad { color: #c0392b; font-weight: bold; }
figure { display: inline-block; margin: 0 6px 0 0; } figcaption { font-size: 80%; text-align: center; }
"""


def _write_text(path: Path, text: str) -> None:
    tmp = temporary_name(path)
    tmp.write_text(text, encoding="utf-8")
    commit(tmp, path)


def _metric_rows(r: PairResult) -> str:
    t = r.thresholds
    if r.max_error is None:
        return ""

    def row(label, value, limit, bad):
        cls = ' class="bad"' if bad else ""
        return f"<tr><td>{label}</td><td{cls}>{value}</td><td>{limit}</td></tr>"

    rows = [
        row("max error", f"{r.max_error:.5f} @ {r.max_pixel} {html.escape(str(r.max_channel))}",
            f"hard-fail {t['hard_fail']:g}", r.max_error > t["hard_fail"]),
        row("pixels over fail", f"{100 * r.fail_share:.3f}%",
            f"fail {t['fail']:g}, at most {t['fail_percent']:g}%", 100 * r.fail_share > t["fail_percent"]),
        row("pixels over warn", f"{100 * r.warn_share:.3f}%",
            f"warn {t['warn']:g}, at most {t['warn_percent']:g}%", False),
        row("FLIP mean", "n/a" if r.flip_mean is None else f"{r.flip_mean:.4f}",
            "no limit" if t["flip_max"] is None else f"flip-max {t['flip_max']:g}",
            t["flip_max"] is not None and r.flip_mean is not None and r.flip_mean > t["flip_max"]),
        row("mean / RMS", f"{r.mean_error:.6f} / {r.rms:.6f}", "", False),
        row("PSNR", "inf" if r.psnr == float("inf") else f"{r.psnr:.2f} dB", "", False),
        row("NaN/Inf", str(r.nonfinite), "none allowed", r.nonfinite > 0),
    ]
    return '<table class="metrics">' + "".join(rows) + "</table>"


def _images(r: PairResult, outdir: Path) -> str:
    cells = []
    if r.artifacts:
        for kind in ("golden", "actual", "diff", "flip", "overlay"):
            if kind in r.artifacts:
                src = html.escape(quote(r.artifacts[kind]))
                cells.append(f'<figure><a href="{src}"><img src="{src}" alt="{kind}"></a>'
                             f"<figcaption>{kind}</figcaption></figure>")
    else:
        for kind, path in (("golden", r.golden), ("actual", r.actual)):
            if path and path.lower().endswith(".png"):
                src = html.escape(quote(Path(os.path.relpath(Path(path).resolve(),
                                                             outdir.resolve())).as_posix()))
                cells.append(f'<figure><a href="{src}"><img src="{src}" alt="{kind}"></a>'
                             f"<figcaption>{kind}</figcaption></figure>")
    return "".join(cells)


def write_html(results: list[PairResult], outdir: Path, title: str) -> Path:
    """One row per pair, failures first; thumbnails open full size."""
    ordered = sorted(results, key=lambda r: (_ORDER[r.verdict], r.name))
    counts = {v: sum(r.verdict == v for r in results) for v in (FAIL, WARN, PASS)}
    rows = []
    for r in ordered:
        reasons = "<br>".join(html.escape(x) for x in r.reasons)
        rows.append(
            f'<tr><td><b>{html.escape(r.name)}</b><br><span class="verdict {r.verdict}">{r.verdict}</span>'
            f"<br>{reasons}</td><td>{_images(r, outdir)}</td><td>{_metric_rows(r)}</td></tr>")
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{_STYLE}</style></head><body><h1>{html.escape(title)}</h1>"
            f"<p>{counts[FAIL]} failed, {counts[WARN]} warned, {counts[PASS]} passed. "
            "Diff: absolute difference scaled to its maximum (white); FLIP: perceptual error "
            "(0 black to 1 white); overlay: red over the fail threshold, yellow where an edge "
            "moved by one pixel (anti-aliasing).</p>"
            "<table><tr><th>frame</th><th>golden, actual, diff, FLIP, overlay</th><th>metric, value, threshold</th></tr>"
            + "".join(rows) + "</table></body></html>")
    path = outdir / "report.html"
    _write_text(path, page)
    return path


def write_json(results: list[PairResult], outdir: Path) -> Path:
    path = outdir / "report.json"
    data = {"pairs": [r.to_json() for r in results],
            "failed": sum(r.failed for r in results), "total": len(results)}
    _write_text(path, json.dumps(data, indent=2) + "\n")
    return path


_NOT_XML = re.compile("[^\u0009\u000a\u000d\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _xml_text(text: str) -> str:
    """``text`` with the characters XML 1.0 cannot hold (control characters, lone surrogates)
    replaced by U+FFFD, so junit.xml stays valid whatever the file names hold."""
    return _NOT_XML.sub("\ufffd", text)


def write_junit(results: list[PairResult], outdir: Path, suite: str) -> Path:
    """A JUnit XML file: one test case per frame, failures with their reasons."""
    root = ET.Element("testsuite", name=suite, tests=str(len(results)),
                      failures=str(sum(r.failed for r in results)), errors="0", skipped="0")
    for r in results:
        case = ET.SubElement(root, "testcase", classname=suite, name=_xml_text(r.name))
        if r.failed:
            failure = ET.SubElement(case, "failure", message=_xml_text("; ".join(r.reasons)))
            failure.text = _xml_text(r.summary())
        elif r.verdict == WARN:
            ET.SubElement(case, "system-out").text = _xml_text("WARN: " + r.summary())
    path = outdir / "junit.xml"
    _write_text(path, ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n")
    return path


def write_reports(results: list[PairResult], outdir: Path, title: str = "monkey-render compare") -> None:
    """Artifacts for every pair that warned or failed (with both images), then the three reports."""
    from monkey_render.compare.artifacts import write_artifacts

    outdir.mkdir(parents=True, exist_ok=True)
    for r in results:
        if r.verdict != PASS and r.golden and r.actual and r.diff_map is not None:
            write_artifacts(r, outdir)
    write_html(results, outdir, title)
    write_json(results, outdir)
    write_junit(results, outdir, "monkey-render.compare")
