"""The ``monkey-render`` command: parse, validate, build a job, call the library.

Bad input exits with status 2 and one line on stderr; other failures with status 1.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import click

from monkey_render import __version__
from monkey_render.errors import BadInputError, MonkeyRenderError
from monkey_render.gl_context import BACKEND_ENV, BACKENDS
from monkey_render.writers import FORMATS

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
@click.option("--size", callback=_parse_size, metavar="WxH", help="Frame size in pixels (default: the scene's).")
@click.option("--format", "fmt", type=click.Choice(FORMATS, case_sensitive=False), default="png",
              show_default=True, help="png: 8-bit, clamped; exr: half-float RGBA + Z, unclamped.")
@click.option("--alpha", is_flag=True, help="PNG with an alpha channel (RGBA); EXR always has one.")
@click.option("--mesh", metavar="PATH", help="Draw this mesh (OBJ, glTF/GLB, PLY, STL, OFF) instead of the scene's.")
@_backend_option
@click.option("-q", "--quiet", is_flag=True, help="No progress bar.")
def render(outdir, scene, frames, start, size, fmt, alpha, mesh, backend, quiet):
    """Render frames of a scene into OUTDIR as frame_0000.png, frame_0001.png, ..."""
    from tqdm import tqdm

    from monkey_render import job as jobs
    from monkey_render.gl_context import create_context
    from monkey_render.scene_loader import load_scene

    loaded = jobs.apply_overrides(load_scene(scene), size=size, mesh=mesh)
    job = jobs.RenderJob(scene=loaded, outdir=outdir, frames=frames, start=start,
                         format=fmt.lower(), alpha=alpha)
    jobs.validate_meshes(loaded)
    with create_context(backend) as gl:
        with tqdm(total=job.frames, unit="frame", disable=True if quiet else None,
                  file=sys.stderr, leave=False) as bar:
            written = jobs.run(gl, job, on_frame=lambda _path: bar.update(1))
    if not quiet:
        click.echo(f"wrote {len(written)} {job.format.upper()} frames to {outdir}", err=True)


@cli.command()
@_backend_option
def info(backend):
    """Print the OpenGL backend, driver and the limits that matter here."""
    from monkey_render.effects.solar_system import max_planets
    from monkey_render.gl_context import create_context

    with create_context(backend) as gl:
        desc = gl.describe()
        limits = gl.limits()
    click.echo(f"backend:  {desc['backend']}")
    click.echo(f"vendor:   {desc['vendor']}")
    click.echo(f"renderer: {desc['renderer']}")
    click.echo(f"version:  {desc['version']}")
    click.echo(f"glsl:     {desc['glsl']}")
    for name, value in limits.items():
        click.echo(f"{name}: {value}")
    most = max_planets(limits["GL_MAX_GEOMETRY_OUTPUT_VERTICES"],
                       limits["GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS"])
    click.echo(f"max planets: {most}")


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


def main(argv: list[str] | None = None) -> None:
    """Console entry point: runs :func:`cli`, turning exceptions into one line and a status."""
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
    except (click.Abort, KeyboardInterrupt):
        _fail("interrupted; frames already written are complete, none is half-written", 130)
    except BadInputError as exc:
        _fail(str(exc), 2)
    except MonkeyRenderError as exc:
        _fail(str(exc), 1)
    except BrokenPipeError:
        sys.exit(1)
    sys.exit(status if isinstance(status, int) else 0)
