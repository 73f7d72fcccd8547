"""The project's exceptions. Library code raises these; only the CLI turns them into exit codes."""


class MonkeyRenderError(Exception):
    """Base class. ``str(err)`` is a one-line message that names the bad value."""


class BadInputError(MonkeyRenderError):
    """Something the user gave (option, file, scene) is wrong. The CLI exits with status 2."""


class ConfigError(BadInputError):
    """An option value or combination is invalid."""


class SceneError(BadInputError):
    """A scene file is missing, unreadable or does not match the schema."""


class MeshError(BadInputError):
    """A mesh file is missing, unreadable, corrupt or empty."""


class ImageError(BadInputError):
    """An image file (texture, skybox face, frame to compare) is missing or unreadable."""


class OutputError(BadInputError):
    """The output folder cannot be used."""


class LimitError(BadInputError):
    """A request exceeds what the GL context allows (size, geometry output)."""


class ContextError(MonkeyRenderError):
    """No usable OpenGL context could be created: exit status 3 (retry on another node)."""


class FrameWriteError(MonkeyRenderError):
    """A frame could not be written (disk full, file size limit, folder removed mid-run): a
    runtime failure, exit status 1; the message names the frame, not its temporary file."""


class WorkerError(MonkeyRenderError):
    """A worker process or the Dask cluster failed (a worker died, the scheduler cannot be
    reached): a runtime failure, exit status 1; a retry may help."""


class IncompleteFramesError(BadInputError):
    """A frame folder to make a video of has missing or damaged frames."""


class JobMismatchError(BadInputError):
    """The output folder holds frames of another job (see ``--overwrite``)."""


class ShaderError(MonkeyRenderError):
    """A shader failed to load, compile or link; the message names the file."""


class Terminated(BaseException):
    """Raised in the main thread on SIGTERM, so a run stops as on Ctrl-C (exit status 130).
    A BaseException, as KeyboardInterrupt is, so that no ``except Exception`` swallows it."""
