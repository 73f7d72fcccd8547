"""The ``monkey-render`` command: parse, validate, build a job, call the library.

Bad input exits with status 2 and one line on stderr; other failures with status 1.
"""
from __future__ import annotations

import re
import signal
import sys
from pathlib import Path

import click

from monkey_render import __version__
from monkey_render.errors import BadInputError, MonkeyRenderError
from monkey_render.gl_context import BACKEND_ENV, BACKENDS, DEVICE_ENV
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
                      help="Fail (exit 1) when the context renders on the CPU (llvmpipe, "
                           "softpipe, swrast).")(fn)
    return _backend_option(_device_option(fn))


def _frame_options(fn):
    """The options that say what a frame is and how it is written: render and bench."""
    options = [
        click.option("--size", callback=_parse_size, metavar="WxH",
                     help="Frame size in pixels (default: the scene's)."),
        click.option("--format", "fmt", type=click.Choice(FORMATS, case_sensitive=False),
                     default="png", show_default=True,
                     help="png: 8-bit, clamped; exr: half-float RGBA + Z, unclamped."),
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


def _build_job(scene, outdir, frames, start, size, fmt, alpha, mesh, samples, encoders,
               png_compression, exr_compression):
    from monkey_render import job as jobs
    from monkey_render.scene_loader import load_scene

    loaded = jobs.apply_overrides(load_scene(scene), size=size, mesh=mesh, samples=samples)
    job = jobs.RenderJob(scene=loaded, outdir=outdir, frames=frames, start=start,
                         format=fmt.lower(), alpha=alpha, png_compression=png_compression,
                         exr_compression=exr_compression.lower(), encoders=encoders)
    jobs.validate_meshes(loaded)
    return job


@click.group(cls=_DefaultGroup, context_settings={"help_option_names": ["-h", "--help"]},
             epilog="Without a command, the arguments go to 'render': monkey-render --frames 120 out/")
@click.version_option(__version__, prog_name=PROG)
def cli():
    """Headless renderer of the Monkey Solar System: PNG/EXR frames with no display or GPU."""


@cli.command()
@click.argument("outdir", type=click.Path(path_type=Path))
@click.option("--scene", default=DEFAULT_SCENE, show_default=True, metavar="NAME|PATH",
              help="A packaged scene name or a scene TOML file.")
@click.option("--frames", type=int, default=120, show_default=True, help="How many frames.")
@click.option("--start", type=int, default=0, show_default=True, help="Index of the first frame.")
@_frame_options
@click.option("-q", "--quiet", is_flag=True, help="No progress bar.")
@click.option("-v", "--verbose", is_flag=True, help="Say which renderer, device and encoders run.")
def render(outdir, scene, frames, start, size, fmt, alpha, mesh, samples, encoders,
           png_compression, exr_compression, backend, device, require_gpu, quiet, verbose):
    """Render frames of a scene into OUTDIR as frame_0000.png, frame_0001.png, ..."""
    from tqdm import tqdm

    from monkey_render import job as jobs
    from monkey_render.gl_context import create_context

    job = _build_job(scene, outdir, frames, start, size, fmt, alpha, mesh, samples, encoders,
                     png_compression, exr_compression)
    with create_context(backend, device, require_gpu=require_gpu) as gl:
        if verbose:
            desc = gl.describe()
            where = f"{desc['backend']}" + (f" device {desc['device']}" if desc["device"] else "")
            click.echo(f"{PROG}: renderer: {desc['renderer']} ({where}); "
                       f"{job.encoder_threads} encoder thread(s)", err=True)
        with tqdm(total=job.frames, unit="frame", disable=True if quiet else None,
                  file=sys.stderr, leave=False) as bar:
            written = jobs.run(gl, job, on_frame=lambda _k, _path: bar.update(1))
    if not quiet:
        click.echo(f"wrote {written} {job.format.upper()} frames to {outdir}", err=True)


@cli.command()
@click.option("--scene", default="solar_system", show_default=True, metavar="NAME|PATH",
              help="A packaged scene name or a scene TOML file.")
@click.option("--frames", type=int, default=240, show_default=True,
              help="Frames measured in each pass, after the warm-up.")
@click.option("--warmup", type=click.IntRange(min=0), default=10, show_default=True,
              help="Frames drawn before measuring.")
@_frame_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench(scene, frames, warmup, size, fmt, alpha, mesh, samples, encoders, png_compression,
          exr_compression, backend, device, require_gpu, as_json):
    """Measure draw, read-back, convert, encode and write per frame, and the render-only and
    end-to-end throughputs (a benchmark: run it on a quiet machine)."""
    import json

    from monkey_render.bench import format_result, run_bench
    from monkey_render.gl_context import create_context

    job = _build_job(scene, Path("."), frames, 0, size, fmt, alpha, mesh, samples, encoders,
                     png_compression, exr_compression)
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
@click.option("--flip-max", type=float, help="Fail when the FLIP mean error is above this.")
def compare(golden, actual, outdir, profile_name, fail, fail_percent, hard_fail, warn, warn_percent, flip_max):
    """Compare GOLDEN with ACTUAL: two image files, or two folders matched by file name.

    Exit status 0: all pass (warnings are printed); 1: at least one failure; 2: bad input."""
    from monkey_render.compare import compare_paths, profile
    from monkey_render.compare.report import write_reports
    from monkey_render.output_dir import prepare_outdir

    thresholds = profile(profile_name).with_overrides(
        fail=fail, fail_percent=fail_percent, hard_fail=hard_fail, warn=warn,
        warn_percent=warn_percent, flip_max=flip_max)
    if outdir is not None:
        prepare_outdir(outdir)
    results = compare_paths(golden, actual, thresholds)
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


class _Terminated(BaseException):
    """Raised in the main thread on SIGTERM. Not a KeyboardInterrupt, which click answers
    with an empty line first (right after a ^C on a terminal, odd in a farm's log)."""


def _interrupt_on_sigterm() -> None:
    """SIGTERM (what Kubernetes, Slurm and ``kill`` send) stops a run as Ctrl-C does."""
    def handler(signum, frame):
        raise _Terminated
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
    except (click.Abort, KeyboardInterrupt, _Terminated):
        _fail("interrupted; frames already written are complete, none is half-written", 130)
    except BadInputError as exc:
        _fail(str(exc), 2)
    except MonkeyRenderError as exc:
        _fail(str(exc), 1)
    except BrokenPipeError:
        sys.exit(1)
    sys.exit(status if isinstance(status, int) else 0)
