"""Fixtures of tests/python: the transeg executable (TSEG_BINARY), and the demo's database
(`transeg generate` + `transeg ingest`, 16 shapes of 4 categories) in a folder made read-only,
with one query mesh per category generated with another seed.

The tests import the build tree's package (PYTHONPATH=build/python, set by ctest); a
TRANSEG_LIBRARY of the caller's environment is dropped so that the package's own way of
finding libtranseg is what gets tested.
"""
import json
import os
import shutil
import stat
import subprocess
import types

import numpy as np
import pytest

os.environ.pop("TRANSEG_LIBRARY", None)


def _env(name):
    value = os.environ.get(name)
    if not value:
        pytest.exit("tests/python: %s is not set; run these tests through ctest" % name, 2)
    return value


class Cli:
    """The transeg executable."""

    def __init__(self, path):
        self.path = path

    def run(self, *args, expect=0):
        """Run `transeg ARGS...`; its CompletedProcess (text), checked against expect."""
        proc = subprocess.run([self.path] + [str(a) for a in args], capture_output=True,
                              text=True)
        if expect is not None and proc.returncode != expect:
            raise AssertionError("transeg %s: exit %d (expected %d)\n%s"
                                 % (" ".join(map(str, args)), proc.returncode, expect,
                                    proc.stderr))
        return proc

    def json(self, *args):
        return json.loads(self.run(*args, "--json", "-q").stdout)


@pytest.fixture(scope="module")
def cli():
    return Cli(_env("TSEG_BINARY"))


def read_off(path):
    """A triangle .off file as numpy arrays, parsed here (not by the library)."""
    with open(path) as f:
        words = [w for line in f for w in line.split("#", 1)[0].split()]
    assert words[0] == "OFF", path
    n_vertices, n_faces = int(words[1]), int(words[2])
    at = 4
    V = np.array(words[at:at + 3 * n_vertices], dtype=np.float64).reshape(n_vertices, 3)
    at += 3 * n_vertices
    rows = np.array(words[at:at + 4 * n_faces], dtype=np.int64).reshape(n_faces, 4)
    assert (rows[:, 0] == 3).all(), "%s: not a triangle mesh" % path
    return V, rows[:, 1:]


def seg_bytes(face_segment):
    """A segmentation as the bytes of a .seg file (one id per line)."""
    return "".join("%d\n" % s for s in face_segment).encode("ascii")


def listing(folder):
    return sorted(os.listdir(folder))


@pytest.fixture(scope="module")
def demo(cli, tmp_path_factory):
    """The demo's database, writable (db) and in a read-only folder (readonly_db)."""
    work = tmp_path_factory.mktemp("demo")
    cli.run("generate", work / "collection", "--per-category", 4, "--subdivisions", 3,
            "--seed", 1)
    cli.run("generate", work / "queries", "--per-category", 1, "--subdivisions", 3, "--seed", 2)
    cli.run("ingest", work / "demo.db", work / "collection" / "manifest.tsv", "-q")
    ro_dir = work / "readonly"
    ro_dir.mkdir()
    shutil.copy(work / "demo.db", ro_dir / "demo.db")
    ro_dir.chmod(stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP)
    yield types.SimpleNamespace(
        work=work, db=work / "demo.db", readonly_dir=ro_dir, readonly_db=ro_dir / "demo.db",
        mesh=work / "queries" / "Jack" / "Jack01.off",
        meshes=sorted((work / "queries").glob("*/*.off")))
    ro_dir.chmod(stat.S_IRWXU)
