"""transeg: transfer part segmentations and semantic labels onto triangle meshes.

A Python interface (ctypes, numpy arrays in and out) over libtranseg, the C library of
api/transeg.h. A database is built by ``transeg ingest DB SOURCE...``; this module opens one
and, for a mesh given as a vertex array V (n, 3) and a triangle array F (m, 3), finds the most
similar stored shapes, a segmentation (one segment id per face) and semantic labels::

    import transeg
    V, F = transeg.load_mesh("chair.off")
    with transeg.Database("shapes.db") as db:        # read-only by default
        for match in db.query(V, F, k=5):
            print(match["name"], match["category"], match["distance"])
        segments = db.segment(V, F, seed=1)            # int32 (m,), as `transeg segment`
        labels, names = db.label(V, F, segmentation=segments)

Errors of the library raise transeg.Error, whose ``code`` is one of the result codes below and
whose message is the library's (naming the file, the option or the argument). Arrays that are
not meshes (wrong shape or type, non-finite coordinates, indices out of range) raise
transeg.ArrayError, an Error that is also a ValueError.

Results equal the ``transeg`` command's for the same mesh, database, seed and parameters.
A Database serialises the calls made on it from several threads; for parallel work open one
Database per thread (the library releases the interpreter lock while it computes).

References: method paper Sec. 3-4.3 (api/transeg.h).
"""

import ctypes
import operator
import os
import threading

import numpy as np

from . import _lib

__all__ = [
    "Database", "Error", "ArrayError", "load_mesh", "thread_cleanup", "__version__",
    "OK", "NOMEM", "INVAL", "IO", "FORMAT", "DB", "SOLVER", "INFEASIBLE", "NUMERIC", "NOTFOUND",
]

_c = _lib.lib

#: The library's version, "MAJOR.MINOR.PATCH" (``transeg --version`` prints the same).
__version__ = _c.transeg_version().decode("ascii")

# Result codes (transeg.h's TRANSEG_*).
OK = 0
NOMEM = 1
INVAL = 2
IO = 3
FORMAT = 4
DB = 5
SOLVER = 6
INFEASIBLE = 7
NUMERIC = 8
NOTFOUND = 9

_OPEN_READONLY = 0x01
_OPEN_READWRITE = 0x02
_OPEN_CREATE = 0x04
_INT32_MAX = 2**31 - 1


def _text(raw):
    return raw.decode("utf-8", "replace") if raw is not None else ""


class Error(Exception):
    """An error of libtranseg: ``code`` (transeg.INVAL, transeg.IO, ...) and ``message``."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code
        self.message = message

    @property
    def name(self):
        """The code's short English name ("database error")."""
        return _text(_c.transeg_errstr(self.code))

    def __str__(self):
        return self.message


class ArrayError(Error, ValueError):
    """A vertex, face or per-face array that does not describe a mesh (code INVAL or FORMAT)."""


# ---------------------------------------------------------------- arrays

def _vertices(V):
    """V as a C-contiguous float64 (n, 3) array of finite coordinates."""
    a = np.asarray(V)
    if a.dtype.kind not in "iuf":
        raise ArrayError(INVAL, "V: dtype %s; vertices must be real numbers (float64)" % a.dtype)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ArrayError(INVAL, "V: shape %s; vertices must be an (n, 3) array" % (a.shape,))
    if a.shape[0] > _INT32_MAX:
        raise ArrayError(INVAL, "V: %d vertices; at most %d" % (a.shape[0], _INT32_MAX))
    a = np.ascontiguousarray(a, dtype=np.float64)
    finite = np.isfinite(a).all(axis=1)
    if not finite.all():
        i = int(np.argmin(finite))
        raise ArrayError(FORMAT, "V[%d] = %s: a coordinate is not finite" % (i, a[i].tolist()))
    return a


def _faces(F, n_vertices):
    """F as a C-contiguous int32 (m, 3) array of indices into n_vertices vertices."""
    a = np.asarray(F)
    if a.dtype.kind not in "iu":
        raise ArrayError(INVAL, "F: dtype %s; faces must be integer vertex indices (int32)"
                         % a.dtype)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ArrayError(INVAL, "F: shape %s; faces must be an (m, 3) array of triangles"
                         % (a.shape,))
    if a.shape[0] > _INT32_MAX:
        raise ArrayError(INVAL, "F: %d faces; at most %d" % (a.shape[0], _INT32_MAX))
    if a.size:
        bad = ((a < 0) | (a >= n_vertices)).any(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise ArrayError(FORMAT, "F[%d] = %s: a vertex index is outside 0..%d (V has %d "
                             "vertices)" % (i, a[i].tolist(), n_vertices - 1, n_vertices))
    return np.ascontiguousarray(a, dtype=np.int32)


def _segmentation(S, n_faces):
    """S as a C-contiguous int32 (m,) array of segment ids 0..m-1."""
    a = np.asarray(S)
    if a.dtype.kind not in "iu":
        raise ArrayError(INVAL, "segmentation: dtype %s; segment ids must be integers" % a.dtype)
    if a.shape != (n_faces,):
        raise ArrayError(INVAL, "segmentation: shape %s; one segment id per face, (%d,)"
                         % (a.shape, n_faces))
    if a.size:
        bad = (a < 0) | (a >= n_faces)
        if bad.any():
            f = int(np.argmax(bad))
            raise ArrayError(FORMAT, "segmentation[%d] = %d: segment ids are 0..%d (one per "
                             "face at most)" % (f, int(a[f]), n_faces - 1))
    return np.ascontiguousarray(a, dtype=np.int32)


def _mesh(V, F):
    v = _vertices(V)
    f = _faces(F, v.shape[0])
    return v, f


def _ptr(a, ctype):
    return a.ctypes.data_as(ctypes.POINTER(ctype))


# ---------------------------------------------------------------- options

def _count(value, what, allow_none):
    if value is None and allow_none:
        return 0
    if isinstance(value, bool):
        raise Error(INVAL, "%s = %r: an integer >= 1 is needed" % (what, value))
    try:
        n = operator.index(value)
    except TypeError:
        raise Error(INVAL, "%s = %r: an integer >= 1 is needed" % (what, value)) from None
    if not 1 <= n <= _INT32_MAX:
        raise Error(INVAL, "%s = %d: it must be at least 1" % (what, n))
    return n


class _Options:
    """A transeg_options and the memory its params point to."""

    def __init__(self, seed, k, n_retrieve, params):
        self.struct = _lib.Options()
        _c.transeg_options_init(ctypes.byref(self.struct))
        if isinstance(seed, bool):
            raise Error(INVAL, "seed = %r: an integer in 0..2^64-1 is needed" % (seed,))
        try:
            seed = operator.index(seed)
        except TypeError:
            raise Error(INVAL, "seed = %r: an integer in 0..2^64-1 is needed" % (seed,)) from None
        if not 0 <= seed < 2**64:
            raise Error(INVAL, "seed = %d: an integer in 0..2^64-1 is needed" % seed)
        self.struct.seed = seed
        self.struct.n_segments = _count(k, "k", True)
        self.struct.n_retrieve = _count(n_retrieve, "n_retrieve", True)
        entries = []
        if params is None:
            params = []
        elif isinstance(params, dict):
            params = ["%s=%s" % (key, value) for key, value in params.items()]
        elif isinstance(params, (str, bytes)):
            params = [params]
        for p in params:
            if not isinstance(p, str):
                raise Error(INVAL, "params: %r is not a 'key=value' string" % (p,))
            entries.append(p.encode("utf-8"))
        self.params = (ctypes.c_char_p * max(1, len(entries)))(*entries)
        self.struct.n_params = len(entries)
        self.struct.params = ctypes.cast(self.params, ctypes.POINTER(ctypes.c_char_p))


# ---------------------------------------------------------------- meshes

def _load_mesh(handle, path, file_faces=False):
    vertices = ctypes.POINTER(ctypes.c_double)()
    faces = ctypes.POINTER(ctypes.c_int32)()
    origin = ctypes.POINTER(ctypes.c_int32)()
    n_vertices = ctypes.c_int32()
    n_faces = ctypes.c_int32()
    n_file_faces = ctypes.c_int32()
    rc = _c.transeg_load_mesh_polygons(handle, os.fsencode(path), ctypes.byref(vertices),
                                       ctypes.byref(n_vertices), ctypes.byref(faces),
                                       ctypes.byref(n_faces), ctypes.byref(origin),
                                       ctypes.byref(n_file_faces))
    if rc != OK:
        raise Error(rc, _text(_c.transeg_errmsg(handle)))
    try:
        V = np.ctypeslib.as_array(vertices, shape=(n_vertices.value, 3)).copy()
        F = np.ctypeslib.as_array(faces, shape=(n_faces.value, 3)).copy()
        T = np.ctypeslib.as_array(origin, shape=(n_faces.value,)).copy()
    finally:
        _c.transeg_free(vertices)
        _c.transeg_free(faces)
        _c.transeg_free(origin)
    return (V, F, T) if file_faces else (V, F)


def load_mesh(path, file_faces=False):
    """Load a mesh (.off incl. COFF / NOFF, .obj, .ply, .stl) as (V float64 (n, 3), F int32 (m, 3)).

    Triangles keep the file's order; a polygon with more than three corners becomes
    consecutive triangles (a fan when convex, ear clipping otherwise). With file_faces=True
    the result is (V, F, T), T int32 (m,) the 0-based file face of each triangle, so a result
    per triangle becomes one per file face with ``out = np.empty(T.max() + 1, r.dtype);
    out[T] = r``. Raises Error (NOTFOUND, IO, FORMAT) naming the file and line.
    """
    handle = ctypes.c_void_p()
    rc = _c.transeg_open_none(ctypes.byref(handle))
    try:
        if rc != OK:
            raise Error(rc, _text(_c.transeg_errmsg(handle)))
        return _load_mesh(handle, path, file_faces)
    finally:
        _c.transeg_close(handle)


def thread_cleanup():
    """Release the ILP solver's state of the calling thread (after its last segment or label)."""
    _c.transeg_thread_cleanup()


# ---------------------------------------------------------------- the database

class Database:
    """An open transeg database (``transeg ingest`` builds one).

    ``Database(path)`` opens it read-only: nothing is written into the database or beside it,
    so a database in a folder the user cannot write serves every call. ``readonly=False``
    opens it read-write (the signature index may then be saved beside it); ``create=True``
    (with readonly=False) creates a missing database. Use it as a context manager or call
    close(). Raises Error when the database cannot be opened (the message names the file).
    """

    def __init__(self, path, readonly=True, create=False):
        self.path = os.fspath(path)
        self.readonly = bool(readonly)
        #: warnings of the last segment() or label() (e.g. a mesh the database cannot explain)
        self.warnings = []
        self._lock = threading.Lock()
        self._handle = None
        flags = _OPEN_READONLY if readonly else _OPEN_READWRITE
        if create:
            flags |= _OPEN_CREATE
        handle = ctypes.c_void_p()
        rc = _c.transeg_open(os.fsencode(self.path), flags, ctypes.byref(handle))
        if rc != OK:
            message = _text(_c.transeg_errmsg(handle))
            _c.transeg_close(handle)
            raise Error(rc, message)
        self._handle = handle

    # -- lifetime

    def close(self):
        """Close the database (again is a no-op)."""
        with self._lock:
            if self._handle is not None:
                _c.transeg_close(self._handle)
                self._handle = None

    @property
    def closed(self):
        return self._handle is None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        handle = getattr(self, "_handle", None)
        if handle is not None and _c is not None:  # (_c is None late in interpreter exit)
            self._handle = None
            _c.transeg_close(handle)

    def __repr__(self):
        state = "closed" if self.closed else ("read-only" if self.readonly else "read-write")
        return "<transeg.Database %r (%s)>" % (self.path, state)

    def _open_handle(self):
        if self._handle is None:
            raise Error(INVAL, "%s: the database is closed" % self.path)
        return self._handle

    def _check(self, rc):
        if rc != OK:
            raise Error(rc, _text(_c.transeg_errmsg(self._handle)))

    def _keep_warnings(self):
        n = _c.transeg_warning_count(self._handle)
        self.warnings = [_text(_c.transeg_warning(self._handle, i)) for i in range(n)]

    # -- calls

    def load_mesh(self, path, file_faces=False):
        """transeg.load_mesh, with the errors on this handle."""
        with self._lock:
            return _load_mesh(self._open_handle(), path, file_faces)

    def query(self, V, F, k=10):
        """The k stored shapes nearest to the mesh by global signature, nearest first.

        Returns a list of at most k dicts: ``name``, ``category`` ("" when the shape has
        none), ``distance`` (signature distance, in [0, sqrt 2]) and ``shape_id`` (the
        database's id), as ``transeg query DB MESH -k K`` lists them.
        """
        k = _count(k, "k", False)
        v, f = _mesh(V, F)
        matches = (_lib.Match * k)()
        n = ctypes.c_int32()
        with self._lock:
            handle = self._open_handle()
            rc = _c.transeg_query(handle, _ptr(v, ctypes.c_double), v.shape[0],
                                  _ptr(f, ctypes.c_int32), f.shape[0], k, matches,
                                  ctypes.byref(n))
            self._check(rc)
            return [{"name": _text(m.name), "category": _text(m.category),
                     "distance": m.distance, "shape_id": m.shape_id}
                    for m in matches[:n.value]]

    def segment(self, V, F, k=None, seed=1, params=None, n_retrieve=None):
        """A segmentation of the mesh by transfer: an int32 array, one segment id per face.

        Ids are 0..n-1, each used, numbered in the order of each segment's first face.
        k: None for the automatic segment count, else exactly k segments. seed: the random
        seed (the same seed, the same result). params: transfer parameters, a dict
        {"sparse.lambda": 0.02} or a list of "key=value" strings (keys: ``transeg params``).
        n_retrieve: database shapes to transfer from (None: the default). The result equals
        ``transeg segment DB MESH -o OUT.seg --seed SEED`` (with ``-k K``, ``--param``).
        """
        options = _Options(seed, k, n_retrieve, params)
        v, f = _mesh(V, F)
        out = np.empty(f.shape[0], dtype=np.int32)
        n_segments = ctypes.c_int32()
        with self._lock:
            handle = self._open_handle()
            rc = _c.transeg_segment(handle, _ptr(v, ctypes.c_double), v.shape[0],
                                    _ptr(f, ctypes.c_int32), f.shape[0],
                                    ctypes.byref(options.struct), _ptr(out, ctypes.c_int32),
                                    ctypes.byref(n_segments))
            self._keep_warnings()
            self._check(rc)
        return out

    def label(self, V, F, segmentation=None, seed=1, params=None, n_retrieve=None):
        """Semantic labels of the mesh by transfer: (labels, names).

        labels is an int32 array, one index into names per face; names is the list of label
        names (those of the retrieved labeled shapes). segmentation: one segment id per face
        (0..n-1) to label segment by segment, or None to label the segmentation the labeling
        finds itself. seed, params, n_retrieve: as in segment(). The result equals
        ``transeg label DB MESH --seed SEED [--seg IN.seg]``.
        """
        options = _Options(seed, None, n_retrieve, params)
        v, f = _mesh(V, F)
        seg = None if segmentation is None else _segmentation(segmentation, f.shape[0])
        out = np.empty(f.shape[0], dtype=np.int32)
        n_labels = ctypes.c_int32()
        names = _lib._names_p()
        with self._lock:
            handle = self._open_handle()
            rc = _c.transeg_label(handle, _ptr(v, ctypes.c_double), v.shape[0],
                                  _ptr(f, ctypes.c_int32), f.shape[0],
                                  None if seg is None else _ptr(seg, ctypes.c_int32),
                                  ctypes.byref(options.struct), _ptr(out, ctypes.c_int32),
                                  ctypes.byref(n_labels), ctypes.byref(names))
            self._keep_warnings()
            self._check(rc)
            label_names = [_text(names[i]) for i in range(n_labels.value)]
        return out, label_names
