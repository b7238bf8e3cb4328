"""Finding and loading libtranseg, and the ctypes prototypes of transeg.h.

The shared library is looked for, in order:

1. the file the environment variable TRANSEG_LIBRARY names (nothing else is tried then);
2. the place _config.py records: the build's libtranseg when this package is the build tree's
   copy, or ``<prefix>/<libdir>/libtranseg.so.MAJOR`` relative to this folder when it is the
   copy ``cmake --install`` put under ``<prefix>/lib/python3/dist-packages/transeg``;
3. the system's search (ctypes.util.find_library, then the soname through the dynamic loader).

Every prototype below mirrors one declaration of api/transeg.h; the structures follow its
layout field by field.
"""

import ctypes
import ctypes.util
import os

try:
    from . import _config
except ImportError:  # the source tree's package: no recorded place
    _config = None

# The library's file name for the dynamic loader: the soname this package was built with, or
# the development link name for the source tree's package.
SONAME = "libtranseg.so" if _config is None else "libtranseg.so.%d" % _config.VERSION_MAJOR


class Match(ctypes.Structure):
    """transeg_match."""

    _fields_ = [
        ("shape_id", ctypes.c_int64),
        ("distance", ctypes.c_double),
        ("name", ctypes.c_char_p),
        ("category", ctypes.c_char_p),
    ]


class Options(ctypes.Structure):
    """transeg_options."""

    _fields_ = [
        ("seed", ctypes.c_uint64),
        ("n_retrieve", ctypes.c_int32),
        ("n_segments", ctypes.c_int32),
        ("n_params", ctypes.c_int32),
        ("params", ctypes.POINTER(ctypes.c_char_p)),
    ]


_db_p = ctypes.c_void_p
_i32 = ctypes.c_int32
_i32_p = ctypes.POINTER(ctypes.c_int32)
_f64_p = ctypes.POINTER(ctypes.c_double)
_names_p = ctypes.POINTER(ctypes.c_char_p)

# name: (result type, argument types)
_PROTOTYPES = {
    "transeg_version": (ctypes.c_char_p, []),
    "transeg_version_number": (ctypes.c_int, []),
    "transeg_errstr": (ctypes.c_char_p, [ctypes.c_int]),
    "transeg_open": (ctypes.c_int, [ctypes.c_char_p, ctypes.c_int, ctypes.POINTER(_db_p)]),
    "transeg_open_none": (ctypes.c_int, [ctypes.POINTER(_db_p)]),
    "transeg_close": (None, [_db_p]),
    "transeg_errcode": (ctypes.c_int, [_db_p]),
    "transeg_errmsg": (ctypes.c_char_p, [_db_p]),
    "transeg_options_init": (None, [ctypes.POINTER(Options)]),
    "transeg_load_mesh": (
        ctypes.c_int,
        [_db_p, ctypes.c_char_p, ctypes.POINTER(_f64_p), _i32_p, ctypes.POINTER(_i32_p), _i32_p],
    ),
    "transeg_load_mesh_polygons": (
        ctypes.c_int,
        [_db_p, ctypes.c_char_p, ctypes.POINTER(_f64_p), _i32_p, ctypes.POINTER(_i32_p), _i32_p,
         ctypes.POINTER(_i32_p), _i32_p],
    ),
    "transeg_free": (None, [ctypes.c_void_p]),
    "transeg_query": (
        ctypes.c_int,
        [_db_p, _f64_p, _i32, _i32_p, _i32, _i32, ctypes.POINTER(Match), _i32_p],
    ),
    "transeg_segment": (
        ctypes.c_int,
        [_db_p, _f64_p, _i32, _i32_p, _i32, ctypes.POINTER(Options), _i32_p, _i32_p],
    ),
    "transeg_label": (
        ctypes.c_int,
        [_db_p, _f64_p, _i32, _i32_p, _i32, _i32_p, ctypes.POINTER(Options), _i32_p, _i32_p,
         ctypes.POINTER(_names_p)],
    ),
    "transeg_warning_count": (ctypes.c_int, [_db_p]),
    "transeg_warning": (ctypes.c_char_p, [_db_p, ctypes.c_int]),
    "transeg_thread_cleanup": (None, []),
}


def _candidates():
    """The (path, where it came from) pairs to try, in order."""
    env = os.environ.get("TRANSEG_LIBRARY")
    if env:
        return [(env, "TRANSEG_LIBRARY")]
    found = []
    if _config is not None:
        path = _config.LIBRARY
        if not os.path.isabs(path):
            path = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), path))
        found.append((path, "the place recorded in " + _config.__file__))
    name = ctypes.util.find_library("transeg")
    if name:
        found.append((name, "ctypes.util.find_library"))
    found.append((SONAME, "the dynamic loader's search path"))
    return found


def _load():
    tried = []
    for path, origin in _candidates():
        try:
            lib = ctypes.CDLL(path)
        except OSError as e:
            tried.append("%s (%s): %s" % (path, origin, e))
            continue
        missing = [name for name in _PROTOTYPES if not hasattr(lib, name)]
        if missing:
            tried.append("%s (%s): lacks %s" % (path, origin, ", ".join(missing)))
            continue
        return lib, path
    raise ImportError("transeg: cannot load libtranseg; tried:\n  " + "\n  ".join(tried) +
                      "\nset TRANSEG_LIBRARY to the path of libtranseg.so")


lib, path = _load()
for _name, (_restype, _argtypes) in _PROTOTYPES.items():
    _fn = getattr(lib, _name)
    _fn.restype = _restype
    _fn.argtypes = _argtypes

if _config is not None and lib.transeg_version_number() // 1000000 != _config.VERSION_MAJOR:
    raise ImportError("transeg: %s is version %s; this module was built for %s"
                      % (path, lib.transeg_version().decode(), _config.VERSION))
