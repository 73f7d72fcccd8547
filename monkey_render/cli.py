"""The ``monkey-render`` command: parse, validate, build a job, call the library.

Bad input exits with status 2 and one line on stderr; other failures with status 1.
"""
from __future__ import annotations

import os
import re
import signal
import sys
from pathlib import Path

import click

from monkey_render import __version__
from monkey_render.errors import BadInputError, ContextError, MonkeyRenderError, Terminated
from monkey_render.gl_context import BACKEND_ENV, BACKENDS, DEVICE_ENV
from monkey_render.progress import PROGRESS_MODES
from monkey_render.video import VIDEO_FORMATS
from monkey_render.writers import (DEFAULT_EXR_COMPRESSION, DEFAULT_PNG_COMPRESSION,
                                   EXR_COMPRESSIONS, FORMATS)

PROG = "monkey-render"
DEFAULT_SCENE = "coursework"
_SIZE = re.compile(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$")


class _DefaultGroup(click.Group):
    """A group whose bare form runs ``render``: ``monkey-render OUTDIR`` = ``monkey-render render OUTDIR``."""

    default_command = "render"

    def parse_args(self, ctx, args):
        if args and args[0] not in self.commands and args[0] not in ("--help", "-h", "--version"):
            args = [self.default_command, *args]
        return super().parse_args(ctx, args)


def _parse_size(ctx, param, value):
    if value is None:
        return None
    m = _SIZE.match(value)
    if not m:
        raise click.BadParameter(f"{value!r} is not WIDTHxHEIGHT, e.g. 1024x768")
    w, h = int(m.group(1)), int(m.group(2))
    if w <= 0 or h <= 0:
        raise click.BadParameter(f"{value!r}: width and height must be positive")
    return w, h


_backend_option = click.option(
    "--backend", type=click.Choice(BACKENDS, case_sensitive=False), envvar=BACKEND_ENV,
    default="auto", show_default=True, show_envvar=True,
    help="OpenGL context: EGL (GPU or Mesa llvmpipe), OSMesa, or EGL then OSMesa.")
_device_option = click.option(
    "--device", envvar=DEVICE_ENV, default="auto", show_default=True, show_envvar=True,
    metavar="auto|N|cpu",
    help="EGL device: the first GPU (else llvmpipe), device N of 'info --devices', or llvmpipe.")


def _context_options(fn):
    """--backend, --device and --require-gpu, shared by the commands that render."""
    fn = click.option("--require-gpu", is_flag=True,
                      help="Fail (exit 3) when the context renders on the CPU (llvmpipe, "
                           "softpipe, swrast).")(fn)
    return _backend_option(_device_option(fn))


def _frame_options(fn):
    """The options that say what a frame is and how it is written: render and bench."""
    options = [
        click.option("--size", callback=_parse_size, metavar="WxH",
                     help="Frame size in pixels (default: the scene's)."),
        click.option("--format", "fmt", type=click.Choice(FORMATS + VIDEO_FORMATS, case_sensitive=False),
                     help="png (default): 8-bit, clamped; exr: half-float RGBA + Z, unclamped; "
                          "mp4, webm, mov, gif: one video file (default: from OUTPUT's suffix)."),
        click.option("--alpha", is_flag=True,
                     help="PNG with an alpha channel (RGBA); EXR always has one."),
        click.option("--mesh", metavar="PATH",
                     help="Draw this mesh (OBJ, glTF/GLB, PLY, STL, OFF) instead of the scene's."),
        click.option("--samples", type=int, metavar="N",
                     help="Multisampling: N samples per pixel (default: the scene's "
                          "[output] samples, 1)."),
        click.option("--encoders", type=int, metavar="N",
                     help="Encoder threads writing frames while the next is drawn "
                          "(default: one per CPU, at most 4). The bytes do not depend on it."),
        click.option("--png-compression", default=DEFAULT_PNG_COMPRESSION, show_default=True,
                     metavar="fast|balanced|small|0-9",
                     help="fast: fpng; balanced: zlib 6; small: zlib 9; or a zlib level."),
        click.option("--exr-compression", default=DEFAULT_EXR_COMPRESSION, show_default=True,
                     type=click.Choice(EXR_COMPRESSIONS, case_sensitive=False),
                     help="EXR compression; lossless: none, rle, zips, zip, piz."),
    ]
    for option in reversed(options):
        fn = option(fn)
    return _context_options(fn)


def _build_job(scene, outdir, frames, size, fmt, alpha, mesh, samples, encoders,
               png_compression, exr_compression, sets=(), video=None, **more):
    """The RenderJob of the options (``jobs.make_job``); ``frames`` is a FrameSet; ``video``
    the --fps, --codec, --crf, --preset and --pix-fmt values, for video formats only."""
    from monkey_render import job as jobs
    from monkey_render.scene_loader import load_scene

    fps, codec, crf, preset, pix_fmt = video or (None,) * 5
    if (fmt or _format_from_suffix(outdir)).lower() not in VIDEO_FORMATS and any(
            v is not None for v in (fps, codec, crf, preset, pix_fmt)):
        raise click.UsageError("--fps, --codec, --crf, --preset and --pix-fmt are for video "
                               "formats (mp4, webm, mov, gif)")
    loaded = jobs.apply_overrides(load_scene(scene, sets), size=size, mesh=mesh, samples=samples)
    return jobs.make_job(loaded, outdir, frames, format=fmt, alpha=alpha, fps=fps, codec=codec,
                         crf=crf, preset=preset, pix_fmt=pix_fmt, png_compression=png_compression,
                         exr_compression=exr_compression.lower(), encoders=encoders, **more)


def _format_from_suffix(output: Path) -> str:
    """A video format when OUTPUT ends in .mp4, .webm, .mov or .gif; else png."""
    suffix = output.suffix.lower().lstrip(".")
    return suffix if suffix in VIDEO_FORMATS else "png"


def _video_options(fn):
    """--fps, --codec, --crf, --preset, --pix-fmt (video formats only)."""
    options = [
        click.option("--fps", type=click.FloatRange(min=0, min_open=True, max=1000),
                     help="Video frame rate (default: the scene's [timeline] fps)."),
        click.option("--codec", help="Video codec (default: libx264 for mp4, libvpx-vp9 for "
                                     "webm, prores_ks for mov, gif for gif)."),
        click.option("--crf", type=int, help="Constant rate factor: lower is better and larger "
                                              "(default 18 for H.264, 32 for VP9)."),
        click.option("--preset", help="x264/x265 speed preset (default veryfast)."),
        click.option("--pix-fmt", help="Pixel format of the video (default yuv420p; ProRes: "
                                       "yuv422p10le, with --alpha yuva444p10le)."),
        click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
                     help="Override a scene key (repeatable): objects.0.solar_system.planets=5, "
                          "camera.fov_y_deg=60, output.background=[0,0,0.1]."),
    ]
    for option in reversed(options):
        fn = option(fn)
    return fn


def _frame_set(ctx: click.Context, frames: int, start: int, spec: str | None):
    """--range SPEC, or --frames N from --start K; not both."""
    from click.core import ParameterSource

    from monkey_render.frame_spec import frames_from, parse_frame_spec

    if spec is None:
        return frames_from(start, frames)
    given = [f"--{name}" for name in ("frames", "start")
             if ctx.get_parameter_source(name) not in (ParameterSource.DEFAULT, None)]
    if given:
        raise click.UsageError(f"--range names the frames itself: drop {' and '.join(given)}")
    return parse_frame_spec(spec)


EXIT_CODES = """Exit status: 0 every frame is in place (rendered now or before); 1 a frame failed to
render or write (a retry may help); 2 bad input (a retry will not help); 3 no usable OpenGL
context on this machine (retry on another); 130 interrupted (Ctrl-C or SIGTERM)."""


@click.group(cls=_DefaultGroup, context_settings={"help_option_names": ["-h", "--help"]},
             epilog="Without a command, the arguments go to 'render': monkey-render --frames 120 out/\n\n"
                    + EXIT_CODES)
@click.version_option(__version__, prog_name=PROG)
def cli():
    """Headless renderer of the Monkey Solar System: PNG/EXR frames and videos, farm runs
    and batches, with no display or GPU."""


def _output(ctx, param, value: str) -> Path:
    if not value.strip():
        raise click.BadParameter("is empty: name a folder for frames or a video file",
                                 param_hint="OUTPUT")
    return Path(value)


@cli.command(epilog=EXIT_CODES)
@click.argument("outdir", metavar="OUTPUT", callback=_output)
@click.option("--scene", default=DEFAULT_SCENE, show_default=True, metavar="NAME|PATH",
              help="A packaged scene name or a scene TOML file.")
@click.option("--frames", type=int, default=120, show_default=True, help="How many frames.")
@click.option("--start", type=int, default=0, show_default=True, help="Index of the first frame.")
@click.option("--range", "frame_range", metavar="SPEC",
              help="Frames as farms write them: 1-120, 1-120x2 (step), 3,5,10-20 (instead of "
                   "--frames/--start).")
@_frame_options
@_video_options
@click.option("--shard", metavar="I/N|auto",
              help="Render part I (from 0) of N contiguous parts; auto: from Kubernetes' "
                   "JOB_COMPLETION_INDEX or Slurm's SLURM_ARRAY_TASK_ID.")
@click.option("--shards", type=int, envvar="MONKEY_RENDER_SHARDS", show_envvar=True,
              help="N for --shard auto on Kubernetes (the Job's completions).")
@click.option("--overwrite", is_flag=True,
              help="Render every frame, even over another job's frames in OUTDIR.")
@click.option("--jobs", type=int, default=1, show_default=True,
              help="Local worker processes, each with its own GL context.")
@click.option("--dask", "dask_address", envvar="MONKEY_RENDER_DASK", show_envvar=True,
              metavar="ADDRESS", help="Render on a Dask cluster (tcp://host:8786); workers "
                                      "must see OUTDIR and run one thread each.")
@click.option("--chunk-size", type=int, metavar="N",
              help="Frames per task with --jobs or --dask (default: about 4 tasks per worker).")
@click.option("--progress", type=click.Choice(PROGRESS_MODES), default="auto", show_default=True,
              help="auto: a bar on a terminal; bar; json: one JSON line per event on stderr; none.")
@click.option("-q", "--quiet", is_flag=True, help="Same as --progress none, and no summary line.")
@click.option("-v", "--verbose", is_flag=True, help="Say which renderer, device and encoders run.")
@click.pass_context
def render(ctx, outdir, scene, frames, start, frame_range, size, fmt, alpha, mesh, samples,
           encoders, png_compression, exr_compression, backend, device, require_gpu, fps,
           codec, crf, preset, pix_fmt, sets, shard, shards, overwrite, jobs, dask_address,
           chunk_size, progress, quiet, verbose):
    """Render frames of a scene into OUTPUT, a folder (frame_0000.png, frame_0001.png, ...) or,
    for mp4, webm, mov and gif, one video file (monkey-render --frames 240 out/solar.mp4).

    A re-run of the same job renders only the frames that are missing or damaged (checked
    against the folder's manifest), and keeps a finished video; a different job into the same
    folder or file is refused."""
    from monkey_render import job as jobs_module
    from monkey_render.gl_context import ContextSpec
    from monkey_render.progress import make_progress
    from monkey_render.shards import parse_shard

    job = _build_job(scene, outdir, _frame_set(ctx, frames, start, frame_range), size, fmt,
                     alpha, mesh, samples, encoders, png_compression, exr_compression,
                     sets=sets, video=(fps, codec, crf, preset, pix_fmt),
                     shard=parse_shard(shard, shards), overwrite=overwrite)
    if job.video is not None and (jobs != 1 or dask_address):
        raise click.UsageError("--jobs and --dask render frame files; for a video, render its "
                               "frames with them, then 'monkey-render video FRAMEDIR OUT'")
    spec = ContextSpec(backend, device, require_gpu)
    mode = "none" if quiet else progress
    with _executor(spec, jobs, dask_address, chunk_size) as executor:
        if verbose:
            click.echo(f"{PROG}: {executor.describe()}; {job.encoder_threads} encoder "
                       "thread(s)", err=True)
        run = jobs_module.run_video_job if job.video is not None else jobs_module.run_job
        summary = run(job, executor, make_progress(mode))
    if mode in ("auto", "bar") and job.video is not None:
        done = "kept (already done)" if summary.rendered == 0 else f"wrote {summary.rendered} frames to"
        click.echo(f"{done} {job.video_file}", err=True)
    elif mode in ("auto", "bar"):
        kind = job.format.upper()
        if summary.rendered == 0 and summary.skipped:
            click.echo(f"all {summary.frames} {kind} frames in {outdir} are already done "
                       "(checked against its manifest): nothing to render", err=True)
        else:
            skipped = f" ({summary.skipped} already done)" if summary.skipped else ""
            click.echo(f"wrote {summary.rendered} {kind} frames to {outdir}{skipped}", err=True)


class _executor:
    """The executor for the options, closed on exit: this process, --jobs N, or --dask."""

    def __init__(self, spec, jobs: int, dask_address: str | None, chunk_size: int | None):
        self._args = (spec, jobs, dask_address, chunk_size)
        self._executor = self._gl = None

    def __enter__(self):
        from monkey_render import executors

        spec, jobs, dask_address, chunk_size = self._args
        if dask_address:
            self._executor = executors.DaskExecutor(dask_address, spec, chunk_size)
        elif jobs != 1:
            self._executor = executors.ProcessExecutor(jobs, spec, chunk_size)
        else:
            if chunk_size is not None:
                executors.chunk_size(1, 1, chunk_size)  # still refuse a bad value
            self._gl = spec.create()
            self._executor = executors.LocalExecutor(self._gl)
        return self._executor

    def __exit__(self, *exc):
        if self._executor is not None:
            self._executor.close()
        if self._gl is not None:
            self._gl.release()


@cli.command(epilog="Exit status: 0 every frame is in place as the manifest says; 1 a frame is "
                    "missing or damaged; 2 no manifest, or manifests of several jobs.")
@click.argument("outdir", type=click.Path(path_type=Path))
def verify(outdir):
    """Check that every frame of OUTDIR's job is present with the size and SHA-256 its
    manifest records; list what is missing or damaged."""
    from monkey_render.manifest import verify_outdir

    result = verify_outdir(outdir)
    for name, problem in result.problems:
        click.echo(f"{name}: {problem}")
    good = result.expected - len(result.problems)
    if result.problems:
        click.echo(f"{good} of {result.expected} frames verified; {len(result.problems)} "
                   f"missing or damaged (job {result.job[:12]})", err=True)
        sys.exit(1)
    click.echo(f"all {result.expected} frames verified (job {result.job[:12]})", err=True)


@cli.command(epilog="Exit status: 0 every job succeeded (or was already done); 1 a job failed; "
                    "2 the batch file or one of its jobs is bad (nothing was rendered).")
@click.argument("batch_file", metavar="BATCH.toml", type=click.Path(path_type=Path))
@_context_options
@click.option("--jobs", type=int, default=1, show_default=True,
              help="Run this many jobs side by side in worker processes.")
@click.option("--dask", "dask_address", envvar="MONKEY_RENDER_DASK", show_envvar=True,
              metavar="ADDRESS", help="Run the jobs on a Dask cluster.")
@click.option("--fail-fast", is_flag=True, help="Stop at the first job that fails.")
@click.option("--dry-run", is_flag=True, help="List the expanded jobs; render nothing.")
@click.option("-q", "--quiet", is_flag=True, help="Only the summary table.")
def batch(batch_file, backend, device, require_gpu, jobs, dask_address, fail_fast, dry_run, quiet):
    """Run every job and sweep of BATCH.toml ([defaults], [[jobs]], [[sweeps]]; see
    docs/batch.md). Re-running a batch skips the jobs already done."""
    from monkey_render.batch import load_batch, run_batch
    from monkey_render.gl_context import ContextSpec

    loaded = load_batch(batch_file)
    if dry_run:
        for item in loaded.jobs:
            job = item.job
            frames = job.frames.spec()
            sets = ", ".join(f"{k}={v}" for k, v in item.settings.get("set", {}).items())
            click.echo(f"{item.index:4d}  {item.name:20s} {str(item.output):40s} "
                       f"{job.format:5s} frames {frames}" + (f"  set {sets}" if sets else ""))
        click.echo(f"{len(loaded.jobs)} jobs", err=True)
        return

    def done(item) -> None:
        if not quiet:
            tail = f": {item.message}" if item.message else ""
            click.echo(f"{PROG}: {item.name}: {item.status} ({item.seconds:.1f} s){tail}", err=True)

    ok = run_batch(loaded, ContextSpec(backend, device, require_gpu), jobs, dask_address,
                   fail_fast, on_done=done)
    click.echo(f"{'job':20s} {'output':40s} {'frames':>7s} {'seconds':>8s}  status")
    for item in loaded.jobs:
        frames = len(item.job.indices)
        click.echo(f"{item.name:20s} {str(item.output):40s} {frames:7d} {item.seconds:8.1f}  "
                   f"{item.status}" + (f": {item.message}" if item.message else ""))
    failed = sum(item.status not in ("ok", "done before") for item in loaded.jobs)
    click.echo(f"{len(loaded.jobs) - failed} of {len(loaded.jobs)} jobs succeeded", err=True)
    if not ok:
        sys.exit(1)


@cli.command("contact-sheet")
@click.argument("framedir", type=click.Path(path_type=Path))
@click.argument("sheet", type=click.Path(path_type=Path))
@click.option("--every", type=int, metavar="N", help="Every N-th frame (default: at most 24 frames).")
@click.option("--columns", type=int, default=6, show_default=True)
@click.option("--width", "thumb_width", type=int, default=240, show_default=True,
              help="Width of each frame in the sheet, in pixels.")
def contact_sheet_command(framedir, sheet, every, columns, thumb_width):
    """A PNG grid of every N-th frame of FRAMEDIR, each labelled with its frame number."""
    from monkey_render.contact_sheet import contact_sheet

    shown = contact_sheet(framedir, sheet, every, columns, thumb_width)
    click.echo(f"wrote {sheet}: {shown} frames", err=True)


@cli.command("video")
@click.argument("framedir", type=click.Path(path_type=Path))
@click.argument("output", type=click.Path(path_type=Path))
@click.option("--alpha", is_flag=True, help="Keep alpha (mov and webm only).")
@click.option("--fps", type=click.FloatRange(min=0, min_open=True, max=1000),
              help="Frame rate (default: the scene's [timeline] fps, from the manifest).")
@click.option("--codec", help="Video codec (default: as for render).")
@click.option("--crf", type=int, help="Constant rate factor.")
@click.option("--preset", help="x264/x265 speed preset.")
@click.option("--pix-fmt", help="Pixel format of the video.")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar.")
def video_command(framedir, output, alpha, fps, codec, crf, preset, pix_fmt, quiet):
    """Encode the frames of FRAMEDIR (rendered by shards, --jobs or Dask) into OUTPUT (.mp4,
    .webm, .mov or .gif), after verifying them against FRAMEDIR's manifest."""
    from tqdm import tqdm

    from monkey_render.assemble import assemble_video

    fmt = _format_from_suffix(output)
    if output.suffix.lower().lstrip(".") != fmt:
        raise click.UsageError(f"OUTPUT {output}: name a .mp4, .webm, .mov or .gif file")
    with tqdm(unit="frame", disable=True if quiet else None, file=sys.stderr, leave=False) as bar:
        count = assemble_video(framedir, output, fmt, fps, codec, crf, preset, pix_fmt, alpha,
                               on_frame=lambda _k: bar.update(1))
    if not quiet:
        click.echo(f"wrote {count} frames to {output}", err=True)


@cli.command()
@click.option("--scene", default="solar_system", show_default=True, metavar="NAME|PATH",
              help="A packaged scene name or a scene TOML file.")
@click.option("--frames", type=int, default=240, show_default=True,
              help="Frames measured in each pass, after the warm-up.")
@click.option("--warmup", type=click.IntRange(min=0), default=10, show_default=True,
              help="Frames drawn before measuring.")
@_frame_options
@_video_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench(scene, frames, warmup, size, fmt, alpha, mesh, samples, encoders, png_compression,
          exr_compression, backend, device, require_gpu, fps, codec, crf, preset, pix_fmt, sets,
          as_json):
    """Measure draw, read-back, convert, encode and write per frame, and the render-only and
    end-to-end throughputs (a benchmark: run it on a quiet machine)."""
    import json

    from monkey_render.bench import format_result, run_bench
    from monkey_render.gl_context import create_context

    from monkey_render.frame_spec import frames_from

    fmt = (fmt or "png").lower()
    output = Path(f"bench.{fmt}") if fmt in VIDEO_FORMATS else Path(".")
    job = _build_job(scene, output, frames_from(0, frames), size, fmt, alpha, mesh, samples,
                     encoders, png_compression, exr_compression, sets=sets,
                     video=(fps, codec, crf, preset, pix_fmt))
    with create_context(backend, device, require_gpu=require_gpu) as gl:
        result = run_bench(gl, job, scene, warmup=warmup)
    click.echo(json.dumps(result.as_dict()) if as_json else format_result(result))


@cli.command()
@_backend_option
@_device_option
@click.option("--devices", "list_devices", is_flag=True,
              help="List the EGL devices: index, kind, vendor, renderer, CUDA index.")
def info(backend, device, list_devices):
    """Print the OpenGL backend, driver and the limits that matter here."""
    from monkey_render.effects.solar_system import max_planets
    from monkey_render.gl_context import create_context

    if list_devices:
        _print_devices()
        return
    with create_context(backend, device) as gl:
        desc = gl.describe()
        limits = gl.limits()
    click.echo(f"backend:  {desc['backend']}")
    if desc["device"]:
        click.echo(f"device:   {desc['device']}")
    click.echo(f"vendor:   {desc['vendor']}")
    click.echo(f"renderer: {desc['renderer']}")
    click.echo(f"version:  {desc['version']}")
    click.echo(f"glsl:     {desc['glsl']}")
    for name, value in limits.items():
        click.echo(f"{name}: {value}")
    most = max_planets(limits["GL_MAX_GEOMETRY_OUTPUT_VERTICES"],
                       limits["GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS"])
    click.echo(f"max planets: {most}")


def _print_devices() -> None:
    """One line per EGL device; a context is made on each to read its vendor and renderer."""
    from monkey_render.egl_devices import list_devices
    from monkey_render.errors import MonkeyRenderError
    from monkey_render.gl_context import create_context

    for dev in list_devices():
        try:
            with create_context("egl", dev.index) as gl:
                desc = gl.describe()
            gl_text = f"vendor: {desc['vendor']}; renderer: {desc['renderer']}"
        except MonkeyRenderError as exc:
            gl_text = f"no context: {exc}"
        kind = "cpu" if dev.software else "gpu"
        cuda = "-" if dev.cuda_index is None else str(dev.cuda_index)
        drm = dev.drm_file or "-"
        click.echo(f"{dev.index}: {kind}; {gl_text}; cuda: {cuda}; drm: {drm}")


@cli.command()
@click.argument("golden", type=click.Path(path_type=Path))
@click.argument("actual", type=click.Path(path_type=Path))
@click.option("--out", "outdir", type=click.Path(path_type=Path),
              help="Write diff images (for pairs that warn or fail), report.html, report.json and junit.xml here.")
@click.option("--profile", "profile_name", type=click.Choice(["strict", "cross-driver"]), default="strict",
              show_default=True, help="Default thresholds: strict for the same driver, cross-driver for GPU vs llvmpipe.")
@click.option("--fail", type=float, help="Per-pixel difference that counts as failing.")
@click.option("--fail-percent", type=float, help="Fail when more than this % of pixels exceed --fail.")
@click.option("--hard-fail", type=float, help="Fail when any pixel differs by more than this.")
@click.option("--warn", type=float, help="Per-pixel difference that counts as a warning.")
@click.option("--warn-percent", type=float, help="Warn when more than this % of pixels exceed --warn.")
@click.option("--hard-warn", type=float, help="Warn when any pixel differs by more than this.")
@click.option("--flip-max", type=float, help="Fail when the FLIP mean error is above this.")
def compare(golden, actual, outdir, profile_name, fail, fail_percent, hard_fail, warn, warn_percent,
            hard_warn, flip_max):
    """Compare GOLDEN with ACTUAL: two image files, or two folders matched by file name.

    Exit status 0: all pass (warnings are printed); 1: at least one failure; 2: bad input."""
    from monkey_render.compare import compare_paths, profile
    from monkey_render.compare.report import write_reports
    from monkey_render.output_dir import prepare_outdir

    thresholds = profile(profile_name).with_overrides(
        fail=fail, fail_percent=fail_percent, hard_fail=hard_fail, warn=warn,
        warn_percent=warn_percent, hard_warn=hard_warn, flip_max=flip_max)
    if outdir is not None:
        for side in (golden, actual):
            if side.is_dir() and (outdir.resolve() == side.resolve()
                                  or side.resolve() in outdir.resolve().parents):
                raise click.UsageError(f"--out {outdir} is inside {side}: its pictures would be "
                                       "compared next time; write the report elsewhere")
        prepare_outdir(outdir)
    # FLIP costs 1-2 s a differing pair: only for a FLIP limit or the report's FLIP pictures.
    results = compare_paths(golden, actual, thresholds,
                            flip=thresholds.flip_max is not None or outdir is not None)
    if golden.is_dir() and profile_name == "strict":
        from monkey_render.golden_meta import actual_renderer, driver_note, golden_renderer

        note = driver_note(golden_renderer(golden), actual_renderer(actual))
        if note:
            click.echo(f"{PROG}: note: {note}", err=True)
    for result in results:
        click.echo(result.summary())
    failed = sum(r.failed for r in results)
    warned = sum(r.verdict == "WARN" for r in results)
    if outdir is not None:
        write_reports(results, outdir)
    click.echo(f"{len(results) - failed - warned} passed, {warned} warned, {failed} failed"
               + (f"; report: {outdir / 'report.html'}" if outdir is not None else ""), err=True)
    sys.exit(1 if failed else 0)


def _fail(message: str, status: int) -> None:
    click.echo(f"{PROG}: error: {' '.join(message.split())}", err=True)
    sys.exit(status)


def _interrupt_on_sigterm() -> None:
    """SIGTERM (what Kubernetes, Slurm and ``kill`` send) stops a run as Ctrl-C does."""
    def handler(signum, frame):
        raise Terminated  # not KeyboardInterrupt: click prints a blank line for that
    signal.signal(signal.SIGTERM, handler)


def main(argv: list[str] | None = None) -> None:
    """Console entry point: runs :func:`cli`, turning exceptions into one line and a status."""
    _interrupt_on_sigterm()
    try:
        status = cli.main(args=argv, prog_name=PROG, standalone_mode=False)
    except click.UsageError as exc:
        if type(exc).__name__ == "NoArgsIsHelpError":  # bare 'monkey-render': show the help
            click.echo(exc.ctx.get_help())
            sys.exit(0)
        _fail(exc.format_message() + (f" (see '{PROG} --help')" if exc.ctx is None else
                                      f" (see '{exc.ctx.command_path} --help')"), 2)
    except click.ClickException as exc:
        _fail(exc.format_message(), exc.exit_code or 1)
    except (click.Abort, KeyboardInterrupt, Terminated):
        _fail("interrupted; frames already written are complete, none is half-written", 130)
    except BadInputError as exc:
        _fail(str(exc), 2)
    except ContextError as exc:
        _fail(str(exc), 3)
    except MonkeyRenderError as exc:
        _fail(str(exc), 1)
    except BrokenPipeError:
        sys.exit(1)
    except Exception as exc:  # a bug or a library's surprise: still one line, unless debugging
        if os.environ.get("MONKEY_RENDER_DEBUG"):
            raise
        _fail(f"internal error: {type(exc).__name__}: {exc} (set MONKEY_RENDER_DEBUG=1 for "
              "the traceback)", 1)
    sys.exit(status if isinstance(status, int) else 0)
