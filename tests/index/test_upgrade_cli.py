"""furnish index upgrade: an index of another descriptor version is re-described in place."""

from __future__ import annotations

import sqlite3

import numpy as np
import trimesh
from typer.testing import CliRunner

from index.asset import Asset, MeshRef
from index.store import AssetIndex
from synthesis.cli import app

runner = CliRunner()


def _box_asset(tmp_path, name, extents):
    path = tmp_path / f"{name}.obj"
    trimesh.creation.box(extents=extents).export(path)
    return Asset(id=f"user#{name}", name=name, category="box", source="user", licence="CC0",
                 size=np.asarray(extents, float), mesh=MeshRef(path=str(path), file_type="obj"))


def test_cli_upgrade_redescribes_with_the_current_descriptor(tmp_path):
    path = tmp_path / "idx"
    idx = AssetIndex.open(path)  # the real shapesim descriptor
    idx.add([_box_asset(tmp_path, "a", [1, 1, 1]), _box_asset(tmp_path, "b", [2, 0.5, 1])])
    current = idx.describer.version
    want = idx.catalogue.vector("user#b")
    db = sqlite3.connect(path / "catalogue.sqlite")  # pretend an older furnish wrote it
    db.execute("UPDATE meta SET value=? WHERE key='descriptor'", ('{"version": "best-v0-old", "dim": 3}',))
    db.execute("UPDATE vectors SET vec=?", (np.zeros(3, np.float16).tobytes(),))
    db.commit()
    db.close()

    res = runner.invoke(app, ["index", "info", "--path", str(path)])
    assert res.exit_code != 0 and "furnish index upgrade" in str(res.exception)  # main() prints it as one line

    res = runner.invoke(app, ["index", "upgrade", "--path", str(path)])
    assert res.exit_code == 0, res.output
    assert "re-described 2" in res.output
    again = AssetIndex.open(path)
    assert again.catalogue.get_meta("descriptor")["version"] == current
    assert np.allclose(again.catalogue.vector("user#b"), want)
    res = runner.invoke(app, ["index", "upgrade", "--path", str(path)])
    assert res.exit_code == 0 and "nothing to do" in res.output


def test_cli_upgrade_stores_the_surface_cells_an_older_index_lacks(tmp_path):
    """An index made before pose recovery compared surface cells gets them from `index upgrade`
    (and then has nothing to do); a pose recovered on it is the same as on a fresh index."""
    from index.pose import CELLS_KEY, recover_pose

    path = tmp_path / "idx"
    idx = AssetIndex.open(path)
    idx.add([_box_asset(tmp_path, "a", [1, 1, 1]), _box_asset(tmp_path, "b", [2, 0.5, 1])])
    db = sqlite3.connect(path / "catalogue.sqlite")  # pretend an older furnish wrote it
    db.execute("DELETE FROM turned WHERE rot=?", (CELLS_KEY,))
    db.commit()
    db.close()
    assert len(AssetIndex.open(path).cells_missing()) == 2
    assert AssetIndex.open(path).info()["surface_cells"].startswith("2 assets without them")
    from index.importer import import_paths

    said = []
    new = tmp_path / "crate.obj"
    trimesh.creation.box(extents=[0.5, 0.4, 0.3]).export(new)
    import_paths([new], index=AssetIndex.open(path), unit="m", log=said.append)  # its pose is voted: it says so
    assert any("2 assets" in s and "no surface cells yet" in s for s in said), said
    assert len(AssetIndex.open(path).cells_missing()) < 2  # the vote computed (and stored) what it needed
    db = sqlite3.connect(path / "catalogue.sqlite")  # older again, for the upgrade
    db.execute("DELETE FROM turned WHERE rot=?", (CELLS_KEY,))
    db.commit()
    db.close()
    res = runner.invoke(app, ["index", "upgrade", "--path", str(path)])
    assert res.exit_code == 0 and "surface cells" in res.output and "for 3 assets" in res.output, res.output
    again = AssetIndex.open(path)
    assert again.cells_missing() == [] and again.info()["surface_cells"] == "complete"
    res = runner.invoke(app, ["index", "upgrade", "--path", str(path)])
    assert res.exit_code == 0 and "nothing to do" in res.output
    lying = trimesh.creation.box(extents=[2, 0.5, 1])
    v = np.asarray(lying.vertices)[:, [0, 2, 1]]  # z up
    assert recover_pose(again, v, lying.faces).up == recover_pose(idx, v, lying.faces).up
