"""The one place that creates OpenGL contexts.

Everything else is handed a :class:`GLContext`. Backends: EGL (the GPU driver where one is
installed, Mesa llvmpipe otherwise; no X or Wayland display needed) and OSMesa (libOSMesa
through ctypes, attached to moderngl with ``moderngl.init_context(loader=...)``). ``auto``
tries EGL, then OSMesa. Create one context per process: creating and destroying contexts per
frame is a known source of leaks and failures.

On EGL, ``device`` picks which EGL device renders (``egl_devices`` lists them): ``auto`` the
first GPU, else Mesa's software device; ``cpu`` the software device; a number, that device.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import re
from dataclasses import dataclass
from typing import Callable

import moderngl
import numpy as np

from monkey_render import egl_devices
from monkey_render.errors import ConfigError, ContextError

BACKENDS = ("auto", "egl", "osmesa")
BACKEND_ENV = "MONKEY_RENDER_BACKEND"
DEVICE_ENV = "MONKEY_RENDER_DEVICE"
_SOFTWARE_RENDERER = re.compile(r"llvmpipe|softpipe|swrast|software rasteri[sz]er", re.I)
REQUIRED_GL = 330  # OpenGL 3.3 core

# GL enums that moderngl's ``Context.info`` does not report.
GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS = 0x8DE1
GL_MAX_GEOMETRY_OUTPUT_VERTICES = 0x8DE0
GL_MAX_GEOMETRY_OUTPUT_COMPONENTS = 0x9124
GL_MAX_SAMPLES = 0x8D57
GL_MAX_RENDERBUFFER_SIZE = 0x84E8
GL_MAX_TEXTURE_SIZE = 0x0D33

PACKAGE_HINTS = {
    "egl": "libegl1 libgl1-mesa-dri",
    "osmesa": "libosmesa6",
}

GL_SHADING_LANGUAGE_VERSION = 0x8B8C
GL_PACK_ALIGNMENT = 0x0D05
GL_READ_FRAMEBUFFER, GL_DRAW_FRAMEBUFFER = 0x8CA8, 0x8CA9
GL_COLOR_BUFFER_BIT, GL_DEPTH_BUFFER_BIT = 0x4000, 0x0100
GL_NEAREST = 0x2600
GL_RGB, GL_RGBA, GL_DEPTH_COMPONENT = 0x1907, 0x1908, 0x1902
_GL_TYPES = {np.dtype("u1"): 0x1401, np.dtype("f2"): 0x140B, np.dtype("f4"): 0x1406}

# ctypes releases the GIL for the length of a CFUNCTYPE call: while the driver finishes a frame
# inside glReadPixels, encoder threads run Python.
_GetIntegerv = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))
_GetString = ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_uint)
_PixelStorei = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int)
_ReadPixels = ctypes.CFUNCTYPE(None, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                               ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p)
_Finish = ctypes.CFUNCTYPE(None)
_BindFramebuffer = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)
_BlitFramebuffer = ctypes.CFUNCTYPE(None, *([ctypes.c_int] * 8), ctypes.c_uint, ctypes.c_uint)


def is_software_renderer(renderer: str) -> bool:
    """Whether a GL_RENDERER string names a CPU rasteriser (llvmpipe, softpipe, swrast)."""
    return bool(_SOFTWARE_RENDERER.search(renderer))


class GLContext:
    """A current, headless OpenGL 3.3+ core context.

    Attributes
    ----------
    ctx : moderngl.Context
        The moderngl context; render only into framebuffers you create.
    backend : str
        ``"egl"`` or ``"osmesa"``.
    device : int or None
        The EGL device index (None for OSMesa).
    """

    def __init__(self, ctx: moderngl.Context, backend: str,
                 proc_address: Callable[[str], int], on_release: Callable[[], None] | None = None,
                 device: int | None = None):
        self.ctx = ctx
        self.backend = backend
        self.device = device
        self._proc_address = proc_address
        self._on_release = on_release
        self._released = False
        self._functions: dict[str, object] = {}

    def _function(self, name: str, prototype):
        fn = self._functions.get(name)
        if fn is None:
            address = self._proc_address(name)
            if not address:
                raise ContextError(f"{self.backend}: {name} is not available")
            fn = self._functions[name] = prototype(address)
        return fn

    def read_pixels(self, out: np.ndarray, depth: bool = False) -> None:
        """``glReadPixels`` of the bound framebuffer into C-contiguous ``out``, without the GIL.

        ``out`` is (h, w, 3|4) uint8/float16/float32 colour, or (h, w) float32 window-space depth
        in [0, 1] with ``depth``; row 0 is the *bottom* of the image, as GL stores it."""
        if not out.flags.c_contiguous:
            raise ValueError("read_pixels needs a C-contiguous array")
        h, w = out.shape[:2]
        if depth:
            fmt = GL_DEPTH_COMPONENT
        else:
            fmt = GL_RGB if out.shape[2] == 3 else GL_RGBA
        self._function("glPixelStorei", _PixelStorei)(GL_PACK_ALIGNMENT, 1)
        self._function("glReadPixels", _ReadPixels)(0, 0, w, h, fmt, _GL_TYPES[out.dtype],
                                                    out.ctypes.data)

    def finish(self) -> None:
        """``glFinish``: wait until the driver has finished every command, without the GIL."""
        self._function("glFinish", _Finish)()

    def blit(self, source: moderngl.Framebuffer, target: moderngl.Framebuffer,
             depth: bool = False) -> None:
        """Copy (and resolve, for a multisampled ``source``) colour, and depth with ``depth``,
        pixel for pixel; ``target`` is left bound for drawing and reading."""
        w, h = source.size
        mask = GL_COLOR_BUFFER_BIT | (GL_DEPTH_BUFFER_BIT if depth else 0)
        bind = self._function("glBindFramebuffer", _BindFramebuffer)
        bind(GL_READ_FRAMEBUFFER, source.glo)
        bind(GL_DRAW_FRAMEBUFFER, target.glo)
        self._function("glBlitFramebuffer", _BlitFramebuffer)(0, 0, w, h, 0, 0, w, h, mask,
                                                              GL_NEAREST)
        target.use()  # moderngl tracks the bound framebuffer: tell it, and bind both targets

    def is_software(self) -> bool:
        """Whether this context renders on the CPU (llvmpipe, softpipe, swrast)."""
        return is_software_renderer(str(self.ctx.info.get("GL_RENDERER", "")))

    def get_integer(self, pname: int) -> int:
        """``glGetIntegerv(pname)`` for one value, through the backend's proc-address lookup."""
        address = self._proc_address("glGetIntegerv")
        if not address:
            raise ContextError(f"{self.backend}: glGetIntegerv is not available")
        value = ctypes.c_int(0)
        _GetIntegerv(address)(pname, ctypes.byref(value))
        return int(value.value)

    def get_string(self, pname: int) -> str:
        """``glGetString(pname)`` decoded, or "" when the driver returns NULL."""
        address = self._proc_address("glGetString")
        if not address:
            raise ContextError(f"{self.backend}: glGetString is not available")
        raw = _GetString(address)(pname)
        return raw.decode("utf-8", "replace") if raw else ""

    def glsl_version(self) -> int:
        """The highest GLSL version as a ``#version`` number, e.g. 450 for "4.50"."""
        words = self.get_string(GL_SHADING_LANGUAGE_VERSION).split()
        text = words[0] if words else ""
        major, _, minor = text.partition(".")
        try:
            return int(major) * 100 + int((minor + "00")[:2])
        except ValueError:
            return self.ctx.version_code

    def limits(self) -> dict[str, int]:
        """The limits that matter to monkey-render, by GL enum name."""
        info = self.ctx.info
        viewport = info.get("GL_MAX_VIEWPORT_DIMS", (0, 0))
        return {
            "GL_MAX_GEOMETRY_OUTPUT_VERTICES": self.get_integer(GL_MAX_GEOMETRY_OUTPUT_VERTICES),
            "GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS":
                self.get_integer(GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS),
            "GL_MAX_GEOMETRY_OUTPUT_COMPONENTS": self.get_integer(GL_MAX_GEOMETRY_OUTPUT_COMPONENTS),
            "GL_MAX_SAMPLES": self.get_integer(GL_MAX_SAMPLES),
            "GL_MAX_RENDERBUFFER_SIZE": self.get_integer(GL_MAX_RENDERBUFFER_SIZE),
            "GL_MAX_TEXTURE_SIZE": self.get_integer(GL_MAX_TEXTURE_SIZE),
            "GL_MAX_VIEWPORT_DIMS_W": int(viewport[0]),
            "GL_MAX_VIEWPORT_DIMS_H": int(viewport[1]),
        }

    def max_frame_size(self) -> tuple[int, int]:
        """Largest (width, height) in pixels a frame may have in this context."""
        lim = self.limits()
        side = min(lim["GL_MAX_RENDERBUFFER_SIZE"], lim["GL_MAX_TEXTURE_SIZE"])
        return min(side, lim["GL_MAX_VIEWPORT_DIMS_W"]), min(side, lim["GL_MAX_VIEWPORT_DIMS_H"])

    def describe(self) -> dict[str, str]:
        """Backend, vendor, renderer, GL and GLSL versions as strings."""
        info = self.ctx.info
        return {
            "backend": self.backend,
            "device": "" if self.device is None else str(self.device),
            "vendor": str(info.get("GL_VENDOR", "")),
            "renderer": str(info.get("GL_RENDERER", "")),
            "version": str(info.get("GL_VERSION", "")),
            "glsl": self.get_string(GL_SHADING_LANGUAGE_VERSION),
            "version_code": str(self.ctx.version_code),
        }

    def release(self) -> None:
        """Release the context; safe to call twice."""
        if self._released:
            return
        self._released = True
        self.ctx.release()
        if self._on_release is not None:
            self._on_release()

    def __enter__(self) -> "GLContext":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def resolve_backend(backend: str | None) -> str:
    """The backend name to use: ``backend``, else ``$MONKEY_RENDER_BACKEND``, else ``auto``."""
    name = backend if backend is not None else os.environ.get(BACKEND_ENV, "auto")
    name = name.strip().lower()
    if name not in BACKENDS:
        source = "backend" if backend is not None else BACKEND_ENV
        raise ConfigError(f"unknown {source} {name!r}: choose one of {', '.join(BACKENDS)}")
    return name


def resolve_device(device: str | int | None) -> str | int:
    """``device``, else ``$MONKEY_RENDER_DEVICE``, else ``auto``, checked."""
    if device is None:
        device = os.environ.get(DEVICE_ENV) or None
    return egl_devices.parse_device(device)


def create_context(backend: str | None = None, device: str | int | None = None,
                   require_gpu: bool = False) -> GLContext:
    """Create a headless OpenGL 3.3+ core context.

    ``backend`` is ``auto``, ``egl`` or ``osmesa`` (None reads ``$MONKEY_RENDER_BACKEND``);
    ``device`` is ``auto``, ``cpu`` or an EGL device index (None reads
    ``$MONKEY_RENDER_DEVICE``); a device index needs EGL, so ``auto`` then tries EGL alone.
    ``require_gpu`` refuses a context that renders on the CPU. Raises :class:`ContextError`
    naming each backend tried, why it failed and which Debian packages provide it, and
    :class:`ConfigError` for a device that does not exist.
    """
    name = resolve_backend(backend)
    choice = resolve_device(device)
    if isinstance(choice, int) and name == "osmesa":
        raise ConfigError(f"device {choice}: an EGL device index needs --backend egl or auto "
                          "(OSMesa renders on the CPU only)")
    if name != "auto":
        order: tuple[str, ...] = (name,)
    elif isinstance(choice, int):
        order = ("egl",)  # a device index names an EGL device: no OSMesa fallback
    else:
        order = ("egl", "osmesa")
    failures = []
    gl = None
    for candidate in order:
        try:
            gl = _CREATORS[candidate](choice)
            break
        except ConfigError:
            raise
        except Exception as exc:  # each backend fails in its own way (OSError, ValueError, ...)
            reason = " ".join(str(exc).split()) or type(exc).__name__
            failures.append(f"{candidate}: {reason} (Debian packages: {PACKAGE_HINTS[candidate]})")
    if gl is None:
        raise ContextError("no OpenGL 3.3 core context could be created; tried "
                           + "; ".join(failures))
    if require_gpu and gl.is_software():
        renderer = gl.describe()["renderer"]
        gl.release()
        raise ContextError(f"the OpenGL renderer is {renderer}, which renders on the CPU; "
                           "--require-gpu needs a GPU (see 'monkey-render info --devices')")
    return gl


@dataclass(frozen=True)
class ContextSpec:
    """How to make a context, sent to worker processes that make their own."""

    backend: str | None = None
    device: str | int | None = None
    require_gpu: bool = False

    def create(self) -> GLContext:
        return create_context(self.backend, self.device, require_gpu=self.require_gpu)


def _check_version(ctx: moderngl.Context, backend: str) -> None:
    if ctx.version_code < REQUIRED_GL:
        version = ctx.info.get("GL_VERSION", ctx.version_code)
        ctx.release()
        raise ContextError(f"{backend} gave OpenGL {version}, 3.3 core or newer is required")


def _egl_device_index(choice: str | int) -> int | None:
    """The device index to ask glcontext for; None (its default) where EGL cannot list devices
    and the choice is ``auto``."""
    try:
        devices = egl_devices.list_devices()
    except ContextError:
        if choice == "auto":
            return None
        raise
    return egl_devices.choose_device(choice, devices)


def _create_egl(choice: str | int = "auto") -> GLContext:
    index = _egl_device_index(choice)
    kwargs = {} if index is None else {"device_index": index}
    ctx = moderngl.create_standalone_context(backend="egl", require=REQUIRED_GL, **kwargs)
    _check_version(ctx, "egl")
    egl = egl_devices.libegl()
    return GLContext(ctx, "egl", lambda fn: egl.eglGetProcAddress(fn.encode()) or 0,
                     device=index if index is not None else 0)


class _OSMesaLoader:
    """moderngl loader over an OSMesa context: ``load_opengl_function`` is OSMesaGetProcAddress."""

    _FORMAT, _DEPTH_BITS, _STENCIL_BITS = 0x22, 0x30, 0x31
    _PROFILE, _CORE_PROFILE, _MAJOR, _MINOR = 0x33, 0x34, 0x36, 0x37
    _RGBA, _UNSIGNED_BYTE = 0x1908, 0x1401

    def __init__(self) -> None:
        lib = None
        errors = []
        for libname in ("libOSMesa.so.8", "libOSMesa.so.6", ctypes.util.find_library("OSMesa")):
            if not libname:
                continue
            try:
                lib = ctypes.CDLL(libname)
                break
            except OSError as exc:
                errors.append(str(exc))
        if lib is None:
            raise OSError("libOSMesa not found" + (f" ({errors[0]})" if errors else ""))
        lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
        lib.OSMesaMakeCurrent.restype = ctypes.c_ubyte
        lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint,
                                          ctypes.c_int, ctypes.c_int]
        lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        attrs = (ctypes.c_int * 13)(self._FORMAT, self._RGBA, self._DEPTH_BITS, 24,
                                    self._STENCIL_BITS, 8, self._PROFILE, self._CORE_PROFILE,
                                    self._MAJOR, 3, self._MINOR, 3, 0)
        handle = lib.OSMesaCreateContextAttribs(attrs, None)
        if not handle:
            raise OSError("OSMesaCreateContextAttribs could not create a 3.3 core context")
        # OSMesa needs a colour buffer to be current; frames go to framebuffer objects.
        self._buffer = (ctypes.c_ubyte * 4)()
        if not lib.OSMesaMakeCurrent(handle, self._buffer, self._UNSIGNED_BYTE, 1, 1):
            lib.OSMesaDestroyContext(handle)
            raise OSError("OSMesaMakeCurrent failed")
        self._lib, self._handle = lib, handle

    def load_opengl_function(self, name: str) -> int:
        return self._lib.OSMesaGetProcAddress(name.encode()) or 0

    def release(self) -> None:
        if self._handle:
            self._lib.OSMesaDestroyContext(self._handle)
            self._handle = None


def _create_osmesa(choice: str | int = "auto") -> GLContext:
    loader = _OSMesaLoader()
    try:
        moderngl.init_context(loader=loader)
        ctx = moderngl.get_context()
    except Exception:
        loader.release()
        raise
    _check_version(ctx, "osmesa")
    return GLContext(ctx, "osmesa", loader.load_opengl_function, loader.release)


_CREATORS = {"egl": _create_egl, "osmesa": _create_osmesa}
