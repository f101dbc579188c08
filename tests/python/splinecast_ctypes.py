"""Minimal ctypes access to the splinecast C library, for the tests only
(users have the packaged binding, bindings/python; this one reaches the
single-ray entry points and runs against any build, including the
sanitizer one).  The library path comes from SPLINECAST_LIB (set by CTest)."""
import ctypes as C
import math
import os

import numpy as np

_lib = C.CDLL(os.environ.get("SPLINECAST_LIB", "libsplinecast.so"))


class VolumeDesc(C.Structure):
    _c_name = "sc_volume_desc"  # the layout test compares it with the header
    _fields_ = [("dims", C.c_int32 * 3), ("order", C.c_int32 * 3), ("domain", C.c_int),
                ("placement", C.c_double * 12), ("coeffs", C.POINTER(C.c_double)),
                ("copy_coeffs", C.c_int)]


class Weight(C.Structure):
    _c_name = "sc_weight"
    _fields_ = [("index", C.c_int64), ("weight", C.c_double)]


class CameraDesc(C.Structure):
    _c_name = "sc_camera_desc"
    _fields_ = [("projection", C.c_int), ("width", C.c_int32), ("height", C.c_int32),
                ("flags", C.c_uint), ("dir", C.c_double * 3), ("up", C.c_double * 3),
                ("center", C.c_double * 3), ("pixel_size", C.c_double),
                ("eye", C.c_double * 3), ("target", C.c_double * 3), ("fovy_deg", C.c_double),
                ("frame_lo", C.c_double * 3), ("frame_hi", C.c_double * 3), ("zoom", C.c_double)]


D3 = C.c_double * 3
_lib.sc_context_create.restype = C.c_void_p
_lib.sc_context_create.argtypes = [C.c_void_p]
_lib.sc_context_destroy.argtypes = [C.c_void_p]
_lib.sc_context_error.argtypes = [C.c_void_p, C.POINTER(C.c_char_p)]
_lib.sc_volume_desc_init.argtypes = [C.POINTER(VolumeDesc)]
_lib.sc_volume_create.argtypes = [C.c_void_p, C.POINTER(VolumeDesc), C.POINTER(C.c_void_p)]
_lib.sc_volume_destroy.argtypes = [C.c_void_p]
_lib.sc_ray_weights.argtypes = [C.c_void_p, D3, D3, C.c_double, C.POINTER(Weight), C.c_size_t,
                                C.POINTER(C.c_size_t)]
_lib.sc_ray_tau.argtypes = [C.c_void_p, D3, D3, C.c_double, C.POINTER(C.c_double),
                            C.POINTER(C.c_double)]
_lib.sc_ray_iso_hit.argtypes = [C.c_void_p, D3, D3, C.c_double, C.c_double, C.POINTER(C.c_int),
                                C.POINTER(C.c_double), D3]
_lib.sc_camera_desc_init.argtypes = [C.POINTER(CameraDesc), C.c_int32, C.c_int32]
_lib.sc_camera_create.argtypes = [C.c_void_p, C.POINTER(CameraDesc), C.c_void_p,
                                  C.POINTER(C.c_void_p)]
_lib.sc_camera_destroy.argtypes = [C.c_void_p]
_lib.sc_camera_pixel_ray.argtypes = [C.c_void_p, C.c_int32, C.c_int32, D3, D3,
                                     C.POINTER(C.c_double)]


class Error(RuntimeError):
    pass


class Volume:
    """A volume (owned copy of the coefficients) in its own context."""

    def __init__(self, coeffs, order=(4, 4, 4), domain="valid", placement=None):
        self.P = np.ascontiguousarray(coeffs, dtype=np.float64)
        self.ctx = _lib.sc_context_create(None)
        d = VolumeDesc()
        _lib.sc_volume_desc_init(C.byref(d))
        for a in range(3):
            d.dims[a] = self.P.shape[a]
            d.order[a] = order[a]
        d.domain = {"valid": 0, "full": 1}[domain]
        if placement is not None:
            for x, v in enumerate(np.asarray(placement, dtype=float).ravel()):
                d.placement[x] = v
        d.coeffs = self.P.ctypes.data_as(C.POINTER(C.c_double))
        self.handle = C.c_void_p()
        self._check(_lib.sc_volume_create(self.ctx, C.byref(d), C.byref(self.handle)))
        self.order = tuple(order)

    def _check(self, status):
        if status != 0:
            msg = C.c_char_p()
            _lib.sc_context_error(self.ctx, C.byref(msg))
            raise Error(msg.value.decode())

    def weights(self, origin, direction, smin=-math.inf):
        cap = C.c_size_t(0)
        n = C.c_size_t()
        st = _lib.sc_ray_weights(self.handle, D3(*origin), D3(*direction), smin, None, 0,
                                 C.byref(n))
        if st not in (0, 3):
            self._check(st)
        _lib.sc_context_error(self.ctx, None)
        buf = (Weight * max(n.value, 1))()
        cap = n.value
        self._check(_lib.sc_ray_weights(self.handle, D3(*origin), D3(*direction), smin, buf, cap,
                                        C.byref(n)))
        return {buf[x].index: buf[x].weight for x in range(n.value)}

    def tau(self, origin, direction, smin=-math.inf):
        t, ch = C.c_double(), C.c_double()
        self._check(_lib.sc_ray_tau(self.handle, D3(*origin), D3(*direction), smin, C.byref(t),
                                    C.byref(ch)))
        return t.value, ch.value

    def iso_hit(self, origin, direction, iso, smin=-math.inf):
        hit, s, n = C.c_int(), C.c_double(), D3()
        self._check(_lib.sc_ray_iso_hit(self.handle, D3(*origin), D3(*direction), smin, iso,
                                        C.byref(hit), C.byref(s), n))
        return bool(hit.value), s.value, tuple(n)

    def camera(self, **kw):
        d = CameraDesc()
        _lib.sc_camera_desc_init(C.byref(d), kw.get("width", 16), kw.get("height", 16))
        if "eye" in kw:
            d.projection = 1
            d.eye = D3(*kw["eye"])
            d.fovy_deg = kw.get("fovy", 40)
        if "dir" in kw:
            d.dir = D3(*kw["dir"])
        cam = C.c_void_p()
        self._check(_lib.sc_camera_create(self.ctx, C.byref(d), self.handle, C.byref(cam)))
        return cam

    def pixel_ray(self, cam, col, row):
        o, d, smin = D3(), D3(), C.c_double()
        _lib.sc_camera_pixel_ray(cam, col, row, o, d, C.byref(smin))
        return tuple(o), tuple(d), smin.value

    def close(self):
        _lib.sc_volume_destroy(self.handle)
        _lib.sc_context_destroy(self.ctx)
