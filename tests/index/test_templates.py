"""Merging the templates of similar known models for an unseen one."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from index.store import AssetIndex
from index.templates import merge_templates, rescale_samples
from test_store import BoxDescriber, _asset  # same folder (pytest puts it on sys.path)


@pytest.fixture
def index(tmp_path):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add([
        _asset(tmp_path, "bedA", [1.6, 0.5, 2.0], "bed"),
        _asset(tmp_path, "bedB", [1.4, 0.5, 2.0], "bed"),
        _asset(tmp_path, "lamp", [0.2, 1.8, 0.2], "lamp"),
        _asset(tmp_path, "slab", [3.0, 0.05, 0.3], "shelf"),
    ])
    return idx


def _templates():
    # nightstands 0.3 m beside each bed, at the head end; bedB has none with "cat:chair"
    return {
        ("test#bedA", "cat:nightstand"): np.array([[-1.1, 0.0, -0.8, 0.0], [1.1, 0.0, -0.8, 0.0]]),
        ("test#bedB", "cat:nightstand"): np.array([[-1.0, 0.0, -0.8, 0.1]]),
        ("test#lamp", "cat:nightstand"): np.array([[5.0, 0.0, 5.0, 0.0]]),
    }


def test_rescale_per_axis():
    got = rescale_samples([[1.0, 0.5, 2.0, 0.3]], [1.0, 1.0, 2.0], [2.0, 0.5, 1.0])
    np.testing.assert_allclose(got, [[2.0, 0.25, 1.0, 0.3]])
    with pytest.raises(ValueError, match="positive"):
        rescale_samples([[0, 0, 0, 0]], [0, 1, 1], [1, 1, 1])


def test_union_of_similar_donors_with_provenance(index):
    t = _templates()
    new_bed = trimesh.creation.box(extents=[1.5, 0.5, 2.0])
    merged = merge_templates(index, new_bed, "cat:nightstand", lambda d, p: t.get((d, p)), k=3, cutoff=0.0)
    # the two beds are the nearest donors; the lamp (third) also passes a 0 cut-off
    assert set(merged.donor_ids) >= {"test#bedA", "test#bedB"}
    assert len(merged) == sum(len(t[(d, "cat:nightstand")]) for d in merged.donor_ids)
    a = merged.samples[merged.donors == "test#bedA"]
    # bedA is 1.6 wide, the new bed 1.5: x offsets scale by 1.5 / 1.6
    np.testing.assert_allclose(np.sort(a[:, 0]), [-1.1 * 1.5 / 1.6, 1.1 * 1.5 / 1.6])
    assert np.all(merged.scores[merged.donors == "test#bedA"] >= merged.scores[merged.donors == "test#lamp"].max(initial=0))


def test_cutoff_excludes_dissimilar_donors(index):
    t = _templates()
    new_bed = trimesh.creation.box(extents=[1.5, 0.5, 2.0])
    scores = {m.asset_id: m.score for m in index.similar(new_bed, k=4)}
    beds = min(scores["test#bedA"], scores["test#bedB"])
    others = max(scores["test#lamp"], scores["test#slab"])
    assert beds > others
    cut = (beds + others) / 2
    merged = merge_templates(index, new_bed, "cat:nightstand", lambda d, p: t.get((d, p)), k=4, cutoff=cut)
    assert set(merged.donor_ids) == {"test#bedA", "test#bedB"}
    assert "test#lamp" not in merged.donor_ids
    empty = merge_templates(index, new_bed, "cat:chair", lambda d, p: t.get((d, p)), k=3, cutoff=0.0)
    assert len(empty) == 0 and empty.samples.shape == (0, 4)
