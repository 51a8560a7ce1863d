"""Shared by every test: the analysis cache of mesh files (index.analysis_cache) in a folder of this run's own,
never the user's furnish home (a test that wants another sets FURNISH_ANALYSIS_CACHE itself)."""

import pytest


@pytest.fixture(autouse=True, scope="session")
def _own_analysis_cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("FURNISH_ANALYSIS_CACHE", str(tmp_path_factory.mktemp("analysis-cache")))
    yield
    mp.undo()
