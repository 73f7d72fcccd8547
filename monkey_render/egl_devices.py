"""Listing the EGL devices of this machine (``EGL_EXT_device_enumeration``) and choosing one.

Queries only: no context is made here (``gl_context`` makes them). A device's index is its
position in ``eglQueryDevicesEXT``'s list, the same list glcontext's ``device_index`` uses.
The EGL index is not the CUDA index: where the driver has ``EGL_NV_device_cuda``, each device
also says which CUDA device it is, which is what ``CUDA_VISIBLE_DEVICES`` users know.
"""
from __future__ import annotations

import ctypes
import ctypes.util
from dataclasses import dataclass
from functools import lru_cache

from monkey_render.errors import ConfigError, ContextError

EGL_EXTENSIONS = 0x3055
EGL_DRM_DEVICE_FILE_EXT = 0x3233
EGL_CUDA_DEVICE_NV = 0x323A
SOFTWARE_EXTENSION = "EGL_MESA_device_software"

_QueryDevices = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                                 ctypes.POINTER(ctypes.c_int))
_QueryDeviceString = ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)
_QueryDeviceAttrib = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_void_p, ctypes.c_int,
                                      ctypes.POINTER(ctypes.c_ssize_t))


@dataclass(frozen=True)
class EGLDevice:
    """One EGL device. ``software`` is Mesa's llvmpipe device; ``cuda_index`` is the CUDA
    device number where the driver reports it (NVIDIA), else None."""

    index: int
    extensions: tuple[str, ...]
    drm_file: str | None
    cuda_index: int | None

    @property
    def software(self) -> bool:
        return SOFTWARE_EXTENSION in self.extensions


@lru_cache(maxsize=1)
def libegl() -> ctypes.CDLL:
    """libEGL with ``eglGetProcAddress`` and ``eglQueryString`` typed; loaded once."""
    try:
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
    except OSError as exc:
        raise ContextError(f"EGL is not installed ({exc}); Debian packages: libegl1 "
                           "libgl1-mesa-dri") from None
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    egl.eglQueryString.restype = ctypes.c_char_p
    egl.eglQueryString.argtypes = [ctypes.c_void_p, ctypes.c_int]
    return egl


def _proc(egl: ctypes.CDLL, name: str, prototype):
    address = egl.eglGetProcAddress(name.encode())
    if not address:
        raise ContextError(f"EGL has no {name}: device enumeration is not supported here")
    return prototype(address)


def _string(query, device, name: int) -> str | None:
    raw = query(device, name)
    return raw.decode("utf-8", "replace") if raw else None


def list_devices() -> list[EGLDevice]:
    """Every EGL device, in EGL's order. Raises :class:`ContextError` when EGL or device
    enumeration is missing."""
    egl = libegl()
    client = (egl.eglQueryString(None, EGL_EXTENSIONS) or b"").decode().split()
    if "EGL_EXT_device_enumeration" not in client and "EGL_EXT_device_base" not in client:
        raise ContextError("EGL has no EGL_EXT_device_enumeration: devices cannot be listed")
    query_devices = _proc(egl, "eglQueryDevicesEXT", _QueryDevices)
    query_string = _proc(egl, "eglQueryDeviceStringEXT", _QueryDeviceString)
    query_attrib = _proc(egl, "eglQueryDeviceAttribEXT", _QueryDeviceAttrib)
    count = ctypes.c_int(0)
    if not query_devices(0, None, ctypes.byref(count)):
        raise ContextError("eglQueryDevicesEXT failed")
    handles = (ctypes.c_void_p * max(count.value, 1))()
    if not query_devices(count.value, handles, ctypes.byref(count)):
        raise ContextError("eglQueryDevicesEXT failed")
    devices = []
    for index in range(count.value):
        handle = handles[index]
        extensions = tuple((_string(query_string, handle, EGL_EXTENSIONS) or "").split())
        cuda = None
        if "EGL_NV_device_cuda" in extensions:
            value = ctypes.c_ssize_t(-1)
            if query_attrib(handle, EGL_CUDA_DEVICE_NV, ctypes.byref(value)):
                cuda = int(value.value)
        drm = (_string(query_string, handle, EGL_DRM_DEVICE_FILE_EXT)
               if "EGL_EXT_device_drm" in extensions else None)
        devices.append(EGLDevice(index, extensions, drm, cuda))
    return devices


def parse_device(value: str | int | None) -> str | int:
    """``auto``, ``cpu`` or a device index from an option or ``$MONKEY_RENDER_DEVICE``."""
    if value is None:
        return "auto"
    if isinstance(value, int):
        index = value
    else:
        text = value.strip().lower()
        if text in ("auto", "cpu"):
            return text
        if not text.isdigit():
            raise ConfigError(f"device {value!r}: give auto, cpu or an EGL device index "
                              "(see 'monkey-render info --devices')")
        index = int(text)
    if index < 0:
        raise ConfigError(f"device {index}: an EGL device index is 0 or more")
    return index


def choose_device(choice: str | int, devices: list[EGLDevice]) -> int:
    """The EGL device index for ``choice``: ``auto`` is the first GPU (a non-software device),
    else the software one; ``cpu`` the software device; a number, that device."""
    if not devices:
        raise ContextError("EGL lists no devices")
    if choice == "auto":
        gpus = [d for d in devices if not d.software]
        return (gpus or devices)[0].index
    if choice == "cpu":
        for device in devices:
            if device.software:
                return device.index
        raise ConfigError("device cpu: EGL lists no software device (Mesa's llvmpipe; Debian "
                          "package libegl-mesa0), use --backend osmesa for software rendering")
    if choice >= len(devices):
        listed = ", ".join(str(d.index) for d in devices)
        raise ConfigError(f"device {choice}: this machine has {len(devices)} EGL "
                          f"device{'s' if len(devices) != 1 else ''} ({listed}); see "
                          "'monkey-render info --devices'")
    return int(choice)
