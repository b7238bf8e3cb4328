"""Tests the Python module (python/transeg) against the transeg executable on the demo's
database: load_mesh reads what the file holds, query / segment / label return what
`transeg query|segment|label` print or write for the same mesh and seed, a read-only database
in a read-only folder serves every call and gains nothing beside it, array inputs of other
dtypes and layouts give the same results, and bad input raises transeg.Error with the
library's message (or transeg.ArrayError, a ValueError, for arrays that are not meshes).
"""
import os
import shutil
import subprocess
import sys
import threading

import numpy as np
import pytest

import transeg
from conftest import listing, read_off, seg_bytes


@pytest.fixture(scope="module")
def db(demo):
    with transeg.Database(demo.readonly_db) as database:
        yield database


@pytest.fixture(scope="module")
def mesh(demo):
    return transeg.load_mesh(demo.mesh)


def test_version(cli):
    assert cli.run("--version").stdout.strip() == "transeg " + transeg.__version__
    assert transeg.__version__.count(".") == 2


def test_library_is_the_build_trees(cli):
    # the build tree's package loads the build's libtranseg (recorded in its _config.py)
    from transeg import _lib
    build = os.environ["TSEG_BUILD_DIR"]
    assert os.path.realpath(_lib.path).startswith(os.path.realpath(build) + os.sep)


def test_load_mesh(demo):
    V, F = transeg.load_mesh(demo.mesh)
    assert V.dtype == np.float64 and V.shape[1] == 3 and V.flags.c_contiguous
    assert F.dtype == np.int32 and F.shape[1] == 3 and F.flags.c_contiguous
    V_file, F_file = read_off(demo.mesh)
    np.testing.assert_array_equal(F, F_file)
    np.testing.assert_allclose(V, V_file, rtol=0, atol=1e-12)
    assert F.shape[0] == 1280


def test_load_mesh_polygons(tmp_path):
    # A cube of six quads: twelve triangles, each naming the quad it came from.
    cube = tmp_path / "cube.off"
    cube.write_text("OFF\n8 6 0\n"
                    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n")
    V, F = transeg.load_mesh(cube)
    assert F.shape == (12, 3)
    V2, F2, T = transeg.load_mesh(cube, file_faces=True)
    np.testing.assert_array_equal(F, F2)
    assert T.dtype == np.int32 and T.shape == (12,)
    assert sorted(np.bincount(T).tolist()) == [2] * 6
    for t in range(12):  # every triangle uses corners of its quad only
        quad = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                [3, 0, 4, 7]][T[t]]
        assert set(F[t].tolist()) <= set(quad)


def test_load_mesh_errors(demo, tmp_path):
    with pytest.raises(transeg.Error) as e:
        transeg.load_mesh(tmp_path / "missing.off")
    assert e.value.code == transeg.NOTFOUND
    assert "missing.off" in str(e.value)
    assert e.value.name  # the code's name
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(transeg.Error) as e:
        transeg.load_mesh(bad)
    assert e.value.code == transeg.FORMAT
    assert "bad.off" in str(e.value)


def test_query_equals_cli(cli, demo, db, mesh):
    V, F = mesh
    expected = cli.json("query", demo.readonly_db, demo.mesh, "-k", 5)["results"]
    got = db.query(V, F, k=5)
    assert [m["name"] for m in got] == [r["name"] for r in expected]
    assert [m["category"] for m in got] == [r["category"] for r in expected]
    assert [m["shape_id"] for m in got] == [r["id"] for r in expected]
    np.testing.assert_allclose([m["distance"] for m in got],
                               [r["distance"] for r in expected], rtol=1e-8)
    assert got[0]["category"] == "Jack"
    # the default k, and more than the database holds
    assert len(db.query(V, F)) == 10
    assert len(db.query(V, F, k=100)) == 16


@pytest.mark.parametrize("args, kwargs", [
    ([], {}),
    (["-k", "5", "--seed", "3", "--param", "sparse.lambda=0.02"],
     {"k": 5, "seed": 3, "params": {"sparse.lambda": 0.02}}),
])
def test_segment_equals_cli(cli, demo, db, mesh, tmp_path, args, kwargs):
    V, F = mesh
    out = tmp_path / "cli.seg"
    cli.run("segment", demo.readonly_db, demo.mesh, "-o", out, "--seed", kwargs.get("seed", 1),
            *args, "-q")
    segments = db.segment(V, F, **kwargs)
    assert segments.dtype == np.int32 and segments.shape == (F.shape[0],)
    assert seg_bytes(segments) == out.read_bytes()
    if "k" in kwargs:
        assert segments.max() + 1 == kwargs["k"]
    assert isinstance(db.warnings, list)


def test_segment_params_as_strings(db, mesh):
    V, F = mesh
    a = db.segment(V, F, k=4, params={"sparse.lambda": 0.02})
    b = db.segment(V, F, k=4, params=["sparse.lambda=0.02"])
    np.testing.assert_array_equal(a, b)


def test_segment_is_deterministic_and_seeded(db, mesh):
    V, F = mesh
    a = db.segment(V, F, seed=7)
    np.testing.assert_array_equal(a, db.segment(V, F, seed=7))
    # ids 0..n-1, each used, numbered by first face
    ids = np.unique(a)
    np.testing.assert_array_equal(ids, np.arange(ids.size))
    _, first = np.unique(a, return_index=True)
    assert (np.diff(first) > 0).all()


def test_label_equals_cli(cli, demo, db, mesh, tmp_path):
    V, F = mesh
    expected = cli.json("label", demo.readonly_db, demo.mesh, "--seed", 1)
    labels, names = db.label(V, F, seed=1)
    assert labels.dtype == np.int32 and labels.shape == (F.shape[0],)
    assert names == expected["labels"]
    assert [names[l] for l in labels] == expected["face_labels"]
    assert {"spike", "body"} <= set(names)

    # a given segmentation: the CLI's --seg
    seg_file = tmp_path / "in.seg"
    cli.run("segment", demo.readonly_db, demo.mesh, "-o", seg_file, "-q")
    segmentation = np.loadtxt(seg_file, dtype=np.int64)
    expected = cli.json("label", demo.readonly_db, demo.mesh, "--seg", seg_file)
    labels, names = db.label(V, F, segmentation=segmentation)
    assert names == expected["labels"]
    assert [names[l] for l in labels] == expected["face_labels"]
    for s in np.unique(segmentation):  # one label per given segment
        assert np.unique(labels[segmentation == s]).size == 1


def test_other_meshes_segment_like_cli(cli, demo, db, tmp_path):
    for path in demo.meshes:
        if path == demo.mesh:
            continue
        out = tmp_path / (path.stem + ".seg")
        cli.run("segment", demo.readonly_db, path, "-o", out, "-q")
        V, F = read_off(path)  # numpy arrays, not the library's loader
        assert seg_bytes(db.segment(V, F)) == out.read_bytes(), path.name


def test_readonly_folder_unchanged(demo, mesh):
    V, F = mesh
    before = listing(demo.readonly_dir)
    with transeg.Database(demo.readonly_db) as database:
        assert database.readonly
        database.query(V, F, k=3)
        database.segment(V, F, k=3)
        database.label(V, F)
    assert listing(demo.readonly_dir) == before == ["demo.db"]


def test_readwrite(demo, mesh, tmp_path):
    V, F = mesh
    copy = tmp_path / "rw.db"
    shutil.copy(demo.db, copy)
    with transeg.Database(copy, readonly=False) as database:
        assert not database.readonly
        assert database.query(V, F, k=1)[0]["category"] == "Jack"
    created = tmp_path / "new.db"
    with transeg.Database(created, readonly=False, create=True):
        pass
    assert created.exists()


def test_open_errors(demo, tmp_path):
    with pytest.raises(transeg.Error) as e:
        transeg.Database(tmp_path / "no-such.db")
    assert e.value.code == transeg.IO
    assert "no-such.db" in str(e.value) and "No such file" in str(e.value)
    assert not (tmp_path / "no-such.db").exists()
    not_db = tmp_path / "not-a.db"
    not_db.write_text("not a database at all " * 100)
    with pytest.raises(transeg.Error) as e:
        transeg.Database(not_db)
    assert e.value.code == transeg.DB and "not-a.db" in str(e.value)
    with pytest.raises(transeg.Error) as e:
        transeg.Database(demo.readonly_db, readonly=True, create=True)
    assert e.value.code == transeg.INVAL and "flags" in str(e.value)


def test_call_errors(db, mesh, demo):
    V, F = mesh
    with pytest.raises(transeg.Error) as e:
        db.segment(V, F, params={"no.such.key": 1})
    assert e.value.code == transeg.INVAL and "no.such.key" in str(e.value)
    with pytest.raises(transeg.Error) as e:
        db.segment(V, F, params=["sparse.lambda=-3"])
    assert e.value.code == transeg.INVAL and "sparse.lambda" in str(e.value)
    for bad_k in (0, -2, 1.5, True):
        with pytest.raises(transeg.Error) as e:
            db.segment(V, F, k=bad_k)
        assert e.value.code == transeg.INVAL and "k" in str(e.value)
    with pytest.raises(transeg.Error):
        db.query(V, F, k=0)
    for bad_seed in (-1, 2**64, "1"):
        with pytest.raises(transeg.Error) as e:
            db.segment(V, F, seed=bad_seed)
        assert "seed" in str(e.value)
    # the handle still works after errors
    assert len(db.query(V, F, k=2)) == 2

    closed = transeg.Database(demo.readonly_db)
    closed.close()
    closed.close()
    assert closed.closed
    with pytest.raises(transeg.Error) as e:
        closed.query(V, F)
    assert "closed" in str(e.value)


def test_bad_arrays(db, mesh):
    V, F = mesh
    cases = [
        ((V[:, :2], F), "V: shape"),
        ((V.ravel(), F), "V: shape"),
        ((V.astype(np.complex128), F), "V: dtype"),
        ((V.astype(str), F), "V: dtype"),
        ((V, F[:, :2]), "F: shape"),
        ((V, F.astype(np.float64)), "F: dtype"),
    ]
    nan = V.copy()
    nan[5, 1] = np.nan
    cases.append(((nan, F), "V[5]"))
    inf = V.copy()
    inf[2, 0] = np.inf
    cases.append(((inf, F), "V[2]"))
    out_of_range = F.copy()
    out_of_range[7, 2] = V.shape[0]
    cases.append(((V, out_of_range), "F[7]"))
    negative = F.astype(np.int64)
    negative[3, 0] = -1
    cases.append(((V, negative), "F[3]"))
    huge = F.astype(np.int64)
    huge[0, 0] = 2**40  # would wrap to a valid int32 if converted before checking
    cases.append(((V, huge), "F[0]"))
    for (v, f), message in cases:
        for call in (lambda: db.query(v, f), lambda: db.segment(v, f), lambda: db.label(v, f)):
            with pytest.raises(transeg.ArrayError) as e:
                call()
            assert isinstance(e.value, ValueError)
            assert message in str(e.value), str(e.value)
    # the empty mesh is refused by the library, with its message
    with pytest.raises(transeg.Error) as e:
        db.query(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))
    assert e.value.code == transeg.FORMAT and "at least 3 vertices" in str(e.value)

    for seg, message in [(np.zeros(F.shape[0] - 1, dtype=np.int32), "shape"),
                         (np.zeros(F.shape[0], dtype=np.float64), "dtype"),
                         (np.full(F.shape[0], -1), "segmentation[0]"),
                         (np.full(F.shape[0], F.shape[0]), "segmentation[0]")]:
        with pytest.raises(transeg.ArrayError) as e:
            db.label(V, F, segmentation=seg)
        assert message in str(e.value)


def test_array_conversions(db, mesh):
    # other dtypes, non-contiguous layouts and lists are converted, with the same results
    V, F = mesh
    expected = db.query(V, F, k=4)
    variants = [
        (np.asfortranarray(V), F.astype(np.int64)),
        (np.hstack([V, V])[:, :3], F.astype(np.uint32)),  # a strided view
        (V.tolist(), F.tolist()),
        (V, np.asfortranarray(F.astype(np.int16))),
    ]
    for v, f in variants:
        assert db.query(v, f, k=4) == expected
    np.testing.assert_array_equal(db.segment(V.tolist(), F.astype(np.int64), k=3),
                                  db.segment(V, F, k=3))
    # float32 vertices are widened exactly, so the result equals float64 arrays of those values
    V32 = V.astype(np.float32)
    assert db.query(V32, F, k=4) == db.query(V32.astype(np.float64), F, k=4)


def test_threads(demo, mesh):
    # one Database per thread, in parallel: the results of serial calls
    V, F = mesh
    with transeg.Database(demo.readonly_db) as database:
        expected = [database.segment(V, F, k=k) for k in (3, 4)]
    results = [None, None]

    def work(i, k):
        with transeg.Database(demo.readonly_db) as database:
            results[i] = database.segment(V, F, k=k)
        transeg.thread_cleanup()

    threads = [threading.Thread(target=work, args=(i, k)) for i, k in enumerate((3, 4))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, want in zip(results, expected):
        np.testing.assert_array_equal(got, want)


def test_transeg_library_variable(demo):
    # TRANSEG_LIBRARY wins; a wrong one is an ImportError that names it
    from transeg import _lib
    code = "import transeg, transeg._lib as l; print(l.path); print(transeg.__version__)"
    env = dict(os.environ, TRANSEG_LIBRARY=_lib.path)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [_lib.path, transeg.__version__]
    env["TRANSEG_LIBRARY"] = str(demo.work / "libnothing.so")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert proc.returncode != 0
    assert "ImportError" in proc.stderr and "libnothing.so" in proc.stderr
    assert "TRANSEG_LIBRARY" in proc.stderr
