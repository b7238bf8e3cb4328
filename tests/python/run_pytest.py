"""Runs one pytest file for ctest (tests/python/CMakeLists.txt).

Exit status: pytest's, except 77 (ctest's "skipped") when this interpreter cannot import numpy
or pytest, or when every test of the file skipped; the reasons are printed either way.
Arguments are pytest's.
"""
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as e:
    print("SKIP: %s cannot import %s; install python3-numpy and python3-pytest "
          "(scripts/install-deps.sh)" % (sys.executable, e.name))
    sys.exit(77)


class Outcomes:
    """Counts test outcomes and keeps the skip reasons."""

    def __init__(self):
        self.passed = self.failed = 0
        self.skipped = []

    def pytest_runtest_logreport(self, report):
        if report.skipped:
            reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
            self.skipped.append("%s: %s" % (report.nodeid, reason))
        elif report.failed:
            self.failed += 1
        elif report.when == "call":
            self.passed += 1


outcomes = Outcomes()
rc = pytest.main(["-q", "-rs", "-p", "no:cacheprovider"] + sys.argv[1:], plugins=[outcomes])
if rc == 0 and outcomes.passed == 0 and outcomes.skipped:
    print("SKIP: every test skipped:\n  " + "\n  ".join(outcomes.skipped))
    sys.exit(77)
sys.exit(int(rc))
