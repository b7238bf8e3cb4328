"""Tests the Python module on real data: a database ingested from a few PSB models of
../shared/data/psb-mini.tar.xz (copied out in the benchmark's own folder layout into the test's
scratch folder), and a PSB mesh outside it, parsed into numpy arrays here, segmented by
Database.segment: the .seg bytes equal `transeg segment DB MESH -o OUT.seg --seed 1`'s, the
library's own loader gives the same arrays' result, and the query finds the stored models.
Skipped when the archive is absent.
"""
import os
import re
import tarfile

import numpy as np
import pytest

import transeg
from conftest import read_off, seg_bytes

# Two PSB categories, three models each in the database (Plier 201-203, Bearing 341-343); the
# query is Plier 204.
STORED = {201, 202, 203, 341, 342, 343}
QUERY = 204


@pytest.fixture(scope="module")
def psb(cli, tmp_path_factory):
    archive = os.path.join(os.environ.get("TSEG_DATA_DIR", ""), "psb-mini.tar.xz")
    if not os.access(archive, os.R_OK):
        pytest.skip("psb-mini.tar.xz not found in TSEG_DATA_DIR (%s)" % archive)
    work = tmp_path_factory.mktemp("psb")
    folder = work / "psb"
    entry = re.compile(r"/data/(off/(\d+)\.off|seg/Benchmark/(\d+)/\d+_\d+\.seg)$")
    with tarfile.open(archive) as tar:
        for member in tar:
            m = entry.search(member.name)
            if not m or not member.isfile():
                continue
            model = int(m.group(2) or m.group(3))
            if model in STORED:
                target = folder / member.name.split("/", 1)[1]
            elif model == QUERY and m.group(2):
                target = work / ("%d.off" % QUERY)
            else:
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(tar.extractfile(member).read())
    db = work / "psb.db"
    cli.run("ingest", db, folder, "--layout", "psb", "-q")
    return work, db, work / ("%d.off" % QUERY)


def test_segment_psb_mesh_from_numpy(cli, psb):
    work, db, mesh = psb
    out = work / "cli.seg"
    cli.run("segment", db, mesh, "-o", out, "--seed", 1, "-q")
    V, F = read_off(mesh)
    assert F.shape[0] > 5000
    with transeg.Database(db) as database:
        segments = database.segment(V, F, seed=1)
        assert seg_bytes(segments) == out.read_bytes()
        V2, F2 = transeg.load_mesh(mesh)
        np.testing.assert_array_equal(database.segment(V2, F2, seed=1), segments)
        matches = database.query(V, F, k=6)
    assert matches[0]["name"] in {str(m) for m in STORED}
    assert sorted(m["name"] for m in matches) == sorted(str(m) for m in STORED)
