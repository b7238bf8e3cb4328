"""Tests the installed Python module: `cmake --install` into a scratch prefix puts the package
under <prefix>/lib/python3/dist-packages/transeg, and a python3 started with only that folder
on PYTHONPATH (no TRANSEG_LIBRARY, no LD_LIBRARY_PATH, another working folder) imports it,
loads the prefix's libtranseg.so.MAJOR, and segments a mesh exactly as the installed transeg
executable does.
"""
import os
import subprocess
import sys

from conftest import Cli


def test_installed_module(demo, tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run([os.environ["TSEG_CMAKE"], "--install", os.environ["TSEG_BUILD_DIR"],
                    "--prefix", str(prefix)], check=True, capture_output=True)
    package = prefix / "lib" / "python3" / "dist-packages" / "transeg"
    for name in ("__init__.py", "_lib.py", "_config.py"):
        assert (package / name).is_file(), name

    installed_cli = Cli(str(prefix / "bin" / "transeg"))
    out = tmp_path / "cli.seg"
    installed_cli.run("segment", demo.readonly_db, demo.mesh, "-o", out, "--seed", 1, "-q")

    script = """
import sys, transeg, transeg._lib
V, F = transeg.load_mesh(sys.argv[1])
with transeg.Database(sys.argv[2]) as db:
    seg = db.segment(V, F, seed=1)
open(sys.argv[3], "w").write("".join("%d\\n" % s for s in seg))
print(transeg.__file__)
print(transeg._lib.path)
print(transeg.__version__)
"""
    env = {k: v for k, v in os.environ.items()
           if k not in ("TRANSEG_LIBRARY", "LD_LIBRARY_PATH", "PYTHONPATH")}
    env["PYTHONPATH"] = str(package.parent)
    py_out = tmp_path / "py.seg"
    proc = subprocess.run([sys.executable, "-c", script, str(demo.mesh), str(demo.readonly_db),
                           str(py_out)], env=env, cwd=str(tmp_path), capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stderr
    module_file, library, version = proc.stdout.split()
    assert os.path.realpath(module_file) == os.path.realpath(package / "__init__.py")
    assert os.path.realpath(library).startswith(os.path.realpath(prefix) + os.sep), library
    assert os.path.basename(library).startswith("libtranseg.so.")
    assert installed_cli.run("--version").stdout.strip() == "transeg " + version
    assert py_out.read_bytes() == out.read_bytes()
