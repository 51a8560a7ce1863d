"""Shared by every test: the analysis cache of mesh files (index.analysis_cache) in a folder of this test run's
own, never the user's furnish home (a test that wants another sets FURNISH_ANALYSIS_CACHE itself)."""

import os
import shutil
import tempfile

_KEPT = {}


def pytest_configure(config):
    _KEPT["before"] = os.environ.get("FURNISH_ANALYSIS_CACHE")
    _KEPT["folder"] = tempfile.mkdtemp(prefix="furnish-analysis-cache-")
    os.environ["FURNISH_ANALYSIS_CACHE"] = _KEPT["folder"]


def pytest_unconfigure(config):
    if _KEPT.get("before") is None:
        os.environ.pop("FURNISH_ANALYSIS_CACHE", None)
    else:
        os.environ["FURNISH_ANALYSIS_CACHE"] = _KEPT["before"]
    shutil.rmtree(_KEPT.get("folder", ""), ignore_errors=True)
