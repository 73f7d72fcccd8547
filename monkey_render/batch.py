"""Batch files: many jobs, and parameter sweeps, from one TOML file.

    [defaults]                       # every job starts from these
    scene = "solar_system"
    frames = 120
    size = "640x480"
    output = "out/{name}.mp4"

    [[jobs]]                         # one job each; keys override [defaults]
    name = "wide"
    set = { "camera.fov_y_deg" = 80 }

    [[sweeps]]                       # every combination of the lists (or zip = true)
    output = "out/planets-{objects.0.solar_system.planets}-r{objects.0.solar_system.orbit_radius}.mp4"
    "objects.0.solar_system.planets" = [1, 2, 3, 4]
    "objects.0.solar_system.orbit_radius" = [1.0, 2.0]

Job keys: ``name``, ``scene``, ``output``, ``frames``, ``start``, ``range``, ``size``,
``format``, ``alpha``, ``samples``, ``mesh``, ``fps``, ``codec``, ``crf``, ``preset``,
``pix_fmt``, ``png_compression``, ``exr_compression`` and ``set`` (a table of ``--set``
overrides). In a sweep, a list under a job key sweeps that option; a list under any other
(dotted) key sweeps that scene key. ``output`` is a template: ``{key}`` is replaced by the
job's value of a swept key, a ``set`` key or a job key (``{name}``, ``{index}``: the job's
number in the batch). Relative paths are relative to the batch file. Every job is built and
checked (scene, overrides, options, outputs) before anything renders; two jobs with the same
output are refused.
"""
from __future__ import annotations

import itertools
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from monkey_render.errors import BadInputError, ConfigError, SceneError
from monkey_render.overrides import toml_value

JOB_KEYS = ("name", "scene", "output", "frames", "start", "range", "size", "format", "alpha",
            "samples", "mesh", "fps", "codec", "crf", "preset", "pix_fmt", "png_compression",
            "exr_compression", "set")
_PLACEHOLDER = re.compile(r"\{([A-Za-z0-9_.-]+)\}")
MAX_JOBS = 10_000


@dataclass
class BatchJob:
    """One expanded job: where it came from, its settings and the RenderJob they make."""

    index: int
    origin: str
    settings: dict
    job: object = None
    status: str = "pending"
    message: str = ""
    summary: object = None
    seconds: float = 0.0

    @property
    def name(self) -> str:
        """The job's ``name``, else its output's name without the suffix."""
        if self.settings.get("name"):
            return str(self.settings["name"])
        return self.output.stem if self.job is not None else f"job{self.index}"

    @property
    def output(self) -> Path:
        job = self.job
        return job.video_file if job.video is not None else job.outdir


@dataclass
class Batch:
    path: Path
    jobs: list[BatchJob] = field(default_factory=list)


def load_batch(path: Path) -> Batch:
    """Read, expand and check a batch file (see the module docstring); builds every job."""
    try:
        raw = tomllib.loads(path.read_bytes().decode("utf-8-sig"))
    except FileNotFoundError:
        raise SceneError(f"{path}: batch file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: cannot read the batch file: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: invalid TOML: {exc}") from None
    unknown = set(raw) - {"defaults", "jobs", "sweeps"}
    if unknown:
        raise SceneError(f"{path}: unknown table {sorted(unknown)[0]!r}: use [defaults], "
                         "[[jobs]] and [[sweeps]]")
    defaults = raw.get("defaults", {})
    _check_keys(defaults, f"{path.name}: [defaults]")
    expanded: list[tuple[str, dict]] = []
    for i, entry in enumerate(raw.get("jobs", [])):
        _check_keys(entry, f"{path.name}: jobs[{i}]")
        expanded.append((f"jobs[{i}]", _merge(defaults, entry)))
    for i, sweep in enumerate(raw.get("sweeps", [])):
        expanded.extend(_expand_sweep(defaults, sweep, f"{path.name}: sweeps[{i}]"))
    if not expanded:
        raise SceneError(f"{path}: no jobs: add [[jobs]] or [[sweeps]] tables")
    if len(expanded) > MAX_JOBS:
        raise SceneError(f"{path}: {len(expanded)} jobs, more than {MAX_JOBS}")
    batch = Batch(path)
    seen: dict[Path, str] = {}
    for index, (origin, settings) in enumerate(expanded):
        item = BatchJob(index, origin, settings)
        try:
            item.job = build_job(settings, path.parent, index)
        except BadInputError as exc:
            raise type(exc)(f"{origin} ({item.name}): {exc}") from None
        out = item.output.resolve()
        if out in seen:
            raise ConfigError(f"{origin} ({item.name}) and {seen[out]} write the same output "
                              f"{item.output}")
        seen[out] = f"{origin} ({item.name})"
        batch.jobs.append(item)
    return batch


def _check_keys(table: dict, where: str) -> None:
    for key in table:
        if key not in JOB_KEYS:
            raise SceneError(f"{where}: unknown key {key!r}")


def _merge(defaults: dict, entry: dict) -> dict:
    merged = {**defaults, **entry}
    merged["set"] = {**defaults.get("set", {}), **entry.get("set", {})}
    return merged


def _expand_sweep(defaults: dict, sweep: dict, where: str) -> list[tuple[str, dict]]:
    sweep = dict(sweep)
    paired = sweep.pop("zip", False)
    fixed = {k: v for k, v in sweep.items() if not isinstance(v, list)}
    axes = {k: v for k, v in sweep.items() if isinstance(v, list)}
    for key in fixed:
        if key not in JOB_KEYS:
            raise SceneError(f"{where}: {key!r} is not a job key; a scene key to sweep needs a "
                             "list of values")
    if not axes:
        raise SceneError(f"{where}: nothing to sweep: give a key with a list of values")
    for key, values in axes.items():
        if not values:
            raise SceneError(f"{where}: {key!r} has an empty list")
    names = list(axes)
    if paired:
        lengths = {len(v) for v in axes.values()}
        if len(lengths) > 1:
            raise SceneError(f"{where}: zip = true needs lists of one length, got "
                             + ", ".join(f"{k}: {len(v)}" for k, v in axes.items()))
        combos = list(zip(*axes.values()))
    else:
        combos = list(itertools.product(*axes.values()))
    out = []
    for n, combo in enumerate(combos):
        settings = _merge(defaults, fixed)
        settings["_swept"] = dict(zip(names, combo))
        for key, value in zip(names, combo):
            if key in JOB_KEYS:
                settings[key] = value
            else:
                settings["set"] = {**settings["set"], key: value}
        label = ", ".join(f"{k}={v}" for k, v in zip(names, combo))
        out.append((f"{where}[{n}] ({label})", settings))
    return out


def _fill(template: str, settings: dict, index: int) -> str:
    values = {**{k: v for k, v in settings.items() if k not in ("set", "_swept")},
              **settings.get("set", {}), **settings.get("_swept", {}), "index": index}
    values.setdefault("name", f"job{index}")

    def one(match: re.Match) -> str:
        key = match.group(1)
        if key not in values:
            raise ConfigError(f"output {template!r}: no value for {{{key}}}")
        return str(values[key])

    return _PLACEHOLDER.sub(one, template)


def _size(value) -> tuple[int, int] | None:
    if value is None:
        return None
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) for v in value):
        return value[0], value[1]
    m = re.match(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$", str(value))
    if not m:
        raise ConfigError(f"size {value!r}: give \"WxH\" or [W, H]")
    return int(m.group(1)), int(m.group(2))


def build_job(settings: dict, base: Path, index: int, scene=None):
    """The RenderJob of one expanded job's settings (``scene``: a Scene object to use instead
    of the ``scene`` setting, for the Python API)."""
    from monkey_render import job as jobs
    from monkey_render.frame_spec import frames_from, parse_frame_spec
    from monkey_render.scene_loader import load_scene
    if "output" not in settings:
        raise ConfigError("no output: give output = \"out/{name}.mp4\" (or a folder for frames)")
    output = Path(_fill(str(settings["output"]), settings, index))
    if not output.is_absolute():
        output = base / output
    scene_spec = str(settings.get("scene", "coursework"))
    if ("/" in scene_spec or scene_spec.endswith(".toml")) and not Path(scene_spec).is_absolute():
        scene_spec = str(base / scene_spec)
    overrides = [f"{k}={toml_value(v)}" for k, v in settings.get("set", {}).items()]
    if scene is None:
        scene = load_scene(scene_spec, overrides)
    scene = jobs.apply_overrides(scene, size=_size(settings.get("size")),
                                 mesh=settings.get("mesh"), samples=settings.get("samples"))
    if "range" in settings:
        if "frames" in settings or "start" in settings:
            raise ConfigError("give range, or frames and start, not both")
        frames = parse_frame_spec(str(settings["range"]))
    else:
        frames = frames_from(int(settings.get("start", 0)), int(settings.get("frames", 120)))
    return jobs.make_job(
        scene, output, frames, format=settings.get("format"), alpha=bool(settings.get("alpha", False)),
        fps=settings.get("fps"), codec=settings.get("codec"), crf=settings.get("crf"),
        preset=settings.get("preset"), pix_fmt=settings.get("pix_fmt"),
        png_compression=settings.get("png_compression", "fast"),
        exr_compression=str(settings.get("exr_compression", "zip")).lower(),
        encoders=settings.get("encoders"), overwrite=bool(settings.get("overwrite", False)))


def run_batch(batch: Batch, context, jobs: int = 1, dask_address: str | None = None,
              fail_fast: bool = False, on_done=None) -> bool:
    """Run every job of ``batch``: one after another in this process (one GL context for
    all), or side by side in ``jobs`` worker processes or on a Dask cluster, each worker
    keeping its context from job to job. A failing job does not stop the others unless
    ``fail_fast``. ``on_done(item)`` is called as each job ends. Returns whether all
    succeeded; each item's status is ``ok``, ``done before``, ``failed`` or ``not run``."""
    import time

    from monkey_render.errors import MonkeyRenderError
    from monkey_render.job import run
    from monkey_render.worker import run_whole_job

    def finish(item: BatchJob, summary=None, error: BaseException | None = None) -> None:
        if error is not None:
            item.status, item.message = "failed", " ".join(str(error).split())
        else:
            item.summary, item.seconds = summary, summary.seconds
            item.status = "done before" if summary.rendered == 0 and summary.skipped else "ok"
        if on_done is not None:
            on_done(item)

    if jobs == 1 and not dask_address:
        gl = context.create()
        try:
            for item in batch.jobs:
                t0 = time.perf_counter()
                try:
                    summary = run(gl, item.job)
                except MonkeyRenderError as exc:
                    item.seconds = time.perf_counter() - t0
                    finish(item, error=exc)
                    if fail_fast:
                        break
                    continue
                item.seconds = time.perf_counter() - t0
                finish(item, summary)
        finally:
            gl.release()
    else:
        pool, as_completed, close = _pool(jobs, dask_address)
        try:
            started = {}
            futures = {}
            for item in batch.jobs:
                future = pool(run_whole_job, item.job, context)
                futures[future] = item
                started[future] = time.perf_counter()
            for future in as_completed(list(futures)):
                item = futures[future]
                item.seconds = time.perf_counter() - started[future]
                try:
                    finish(item, future.result())
                except MonkeyRenderError as exc:
                    finish(item, error=exc)
                    if fail_fast:
                        for other in futures:
                            other.cancel()
                        break
        finally:
            close()
    for item in batch.jobs:
        if item.status == "pending":
            item.status = "not run"
    return all(item.status in ("ok", "done before") for item in batch.jobs)


def _pool(jobs: int, dask_address: str | None):
    """(submit, as_completed, close) for a spawn process pool or a Dask cluster."""
    if dask_address:
        from monkey_render.executors import DaskExecutor
        from monkey_render.gl_context import ContextSpec

        dask = DaskExecutor(dask_address, ContextSpec())
        return dask.submit, dask.as_completed, dask.close
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from monkey_render.worker import ignore_interrupts

    if jobs < 1:
        raise ConfigError(f"jobs {jobs}: must be at least 1")
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                               initializer=ignore_interrupts)
    return pool.submit, as_completed, lambda: pool.shutdown(wait=True, cancel_futures=True)
