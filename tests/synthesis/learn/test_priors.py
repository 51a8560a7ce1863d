"""LayoutPriors on synthetic rooms with known structure: strength, templates,
wall priors, persistence, determinism, and Dask giving the same priors."""

from __future__ import annotations

import json

import numpy as np
import shapely
import pytest

from synthesis.errors import PriorsError
from synthesis.learn.graph import invert_samples
from synthesis.learn.priors import LayoutPriors, merge_parts, room_part
from synthesis.room import PlacedObject, Room


def _same(a, b) -> bool:
    """Record lists equal, NaN included (JSON text comparison)."""
    return json.dumps(list(a), sort_keys=True) == json.dumps(list(b), sort_keys=True)


def _bedrooms(n_rooms=40, seed=0):
    """Rooms with a bed against the back wall, two nightstands beside it (related),
    and a plant and a chair dropped uniformly (unrelated)."""
    rng = np.random.default_rng(seed)
    rooms = []
    for r in range(n_rooms):
        w, d = rng.uniform(3.5, 5.0), rng.uniform(3.5, 5.0)
        bx = rng.uniform(1.2, w - 1.2)
        bed = PlacedObject("bed#1", "bed", [bx, 0, 1.0], 0.0, [1.6, 0.5, 2.0])
        objs = [bed]
        for side in (-1, 1):
            jitter = rng.normal(0, 0.02, 2)
            objs.append(PlacedObject("ns#1", "nightstand", [bx + side * 1.1 + jitter[0], 0, 0.25 + jitter[1]], 0.0, [0.4, 0.5, 0.4]))
        objs.append(PlacedObject("plant#1", "plant", [rng.uniform(0.2, w - 0.2), 0, rng.uniform(0.2, d - 0.2)], rng.uniform(-np.pi, np.pi), [0.3, 1, 0.3]))
        objs.append(PlacedObject("chair#1", "chair", [rng.uniform(0.2, w - 0.2), 0, rng.uniform(0.2, d - 0.2)], rng.uniform(-np.pi, np.pi), [0.5, 0.9, 0.5]))
        rooms.append(Room(f"synthetic/{r}", [[0, 0], [w, 0], [w, d], [0, d]], objects=objs))
    return rooms


@pytest.fixture(scope="module")
def fitted():
    return LayoutPriors(seed=3).fit(_bedrooms(), corpus="synthetic")


def test_related_and_unrelated_pairs(fitted):
    rec = {(r["a"], r["b"]): r for r in fitted.pairs()}
    bn = rec[("cat:bed", "cat:nightstand")]
    assert bn["related"] and bn["n_samples"] == 80 and bn["cooccurrence"] == 40
    assert bn["d_value"] > 2 and bn["measures"]["ripley_l"]["related"]
    for other in ("cat:plant", "cat:chair"):
        assert not rec[("cat:bed", other)]["related"], other
        assert rec[("cat:bed", other)]["cooccurrence"] == 40  # co-occurrence cannot tell them apart
    assert set(rec[("cat:bed", "cat:plant")]["measures"]) == {"ripley_l", "clark_evans", "diggle_g", "angle", "concentration"}


def test_template_samples_are_exact_and_inverted_on_demand(fitted):
    t = fitted.template("cat:bed", "cat:nightstand")
    assert t is not None and not t.inverted and t.samples.shape[1] == 4
    # exact de-noised samples: offsets are the real ones (about +-1.1 m beside, 0.75 m behind the bed centre)
    assert np.all(np.abs(np.abs(t.samples[:, 0]) - 1.1) < 0.1)
    assert np.all(np.abs(t.samples[:, 2] + 0.75) < 0.1)
    stored = fitted.templates_.pop(("cat:nightstand", "cat:bed"))
    try:
        inv = fitted.template("cat:nightstand", "cat:bed")
        assert inv.inverted
        np.testing.assert_allclose(inv.samples, invert_samples(t.samples))
    finally:
        fitted.templates_[("cat:nightstand", "cat:bed")] = stored
    assert fitted.template("cat:bed", "cat:plant") is None


def test_wall_prior_of_beds(fitted):
    wp = fitted.wall_prior("cat:bed")
    assert wp["n"] == 40 and wp["against_wall"] == 1.0
    centres = np.asarray(wp["gap"]["centers"])
    assert np.min(np.abs(centres)) < 0.05
    assert np.min(np.abs(np.asarray(wp["orientation"]["centers"]))) < 0.05


def test_save_load_round_trip(tmp_path, fitted):
    fitted.save(tmp_path / "p")
    back = LayoutPriors.load(tmp_path / "p")
    assert _same(back.pairs(), fitted.pairs())
    np.testing.assert_array_equal(back.template("cat:bed", "cat:nightstand").samples, fitted.template("cat:bed", "cat:nightstand").samples)
    assert back.get_params() == fitted.get_params()


def test_load_refuses_damaged_or_foreign(tmp_path, fitted):
    with pytest.raises(PriorsError, match="run 'furnish learn'"):
        LayoutPriors.load(tmp_path / "missing")
    folder = fitted.save(tmp_path / "p")
    (folder / json.loads((folder / "priors.json").read_text())["templates_file"]).write_bytes(b"damaged")
    with pytest.raises(PriorsError, match="does not match"):
        LayoutPriors.load(folder)
    (folder / "priors.json").write_text(json.dumps({"format": "other", "version": 9}))
    with pytest.raises(PriorsError, match="expected furnish-layout-priors"):
        LayoutPriors.load(folder)


def test_same_seed_same_priors_and_reduce_order_does_not_matter():
    rooms = _bedrooms(12, seed=5)
    a = LayoutPriors(seed=1).fit(rooms)
    b = LayoutPriors(seed=1).fit(list(reversed(rooms)))
    assert _same(a.pairs(), b.pairs())
    parts = [room_part(i, r, None, "category", 4, 1) for i, r in enumerate(rooms)]
    one = merge_parts(parts, 50)
    two = merge_parts([merge_parts(parts[6:], 50), merge_parts(parts[:6], 50)], 50)
    for pair in one["edges"]:
        for x, y in zip(one["edges"][pair], two["edges"][pair]):
            np.testing.assert_array_equal(x, y)
    assert one["co"] == two["co"]


def test_not_fitted_is_a_clear_error():
    with pytest.raises(RuntimeError, match="not fitted"):
        list(LayoutPriors().pairs())
    with pytest.raises(ValueError, match="measure"):
        LayoutPriors(measure="nope").fit([])


def test_dask_local_cluster_gives_the_same_priors():
    distributed = pytest.importorskip("distributed")
    rooms = _bedrooms(16, seed=7)
    here = LayoutPriors(seed=2, n_sim=99, alpha=0.02).fit(rooms)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            there = LayoutPriors(seed=2, n_sim=99, alpha=0.02, scheduler=client).fit(rooms)
    assert _same(here.pairs(), there.pairs())
    for pair in here.templates_:
        np.testing.assert_array_equal(here.templates_[pair][0], there.templates_[pair][0])


def _hanging_rooms(n_rooms=12, seed=0):
    """Rooms with a bed at the back wall, a painting hung over it (bottom 1.2 m, 3 cm deep), a
    nightstand with a lamp on it, and a microwave "hung" at 0.9 m against a side wall (it stands on
    a countertop the corpus does not hold, as in iTHOR; 40 cm deep)."""
    rng = np.random.default_rng(seed)
    rooms = []
    for r in range(n_rooms):
        w, d = rng.uniform(4.0, 5.0), rng.uniform(4.0, 5.0)
        bx = rng.uniform(1.5, w - 1.5)
        objs = [PlacedObject("bed#1", "bed", [bx, 0, 1.0], 0.0, [1.6, 0.5, 2.0]),
                PlacedObject("painting#1", "painting", [bx + rng.normal(0, 0.05), 1.2 + rng.normal(0, 0.01), 0.015], 0.0,
                             [0.8, 0.6, 0.03]),
                PlacedObject("ns#1", "nightstand", [bx + 1.1, 0, 0.25], 0.0, [0.4, 0.5, 0.4]),
                PlacedObject("lamp#1", "desk lamp", [bx + 1.1, 0.5, 0.25], 0.0, [0.2, 0.4, 0.2]),
                PlacedObject("mw#1", "microwave", [w - 0.2, 0.9, rng.uniform(1.0, d - 1.0)], -np.pi / 2, [0.5, 0.3, 0.4])]
        rooms.append(Room(f"synthetic/hang{r}", [[0, 0], [w, 0], [w, d], [0, d]], objects=objs))
    return rooms


def test_priors_learn_which_classes_hang_on_walls_and_how_high(tmp_path):
    p = LayoutPriors(seed=0).fit(_hanging_rooms(), corpus="synthetic")
    assert p.wall_prior("cat:painting")["hung"] == 1.0
    assert p.mounting_height("cat:painting") == pytest.approx(1.2, abs=0.02)
    assert p.wall_prior("cat:desk lamp")["hung"] == 0.0  # it stands on the nightstand
    assert p.mounting_height("cat:desk lamp") is None and p.mounting_height("cat:bed") is None
    assert p.wall_prior("cat:microwave")["hung"] == 1.0 and p.mounting_height("cat:microwave") is None  # not thin
    again = LayoutPriors.load(p.save(tmp_path / "pr"))
    assert again.mounting_height("cat:painting") == pytest.approx(p.mounting_height("cat:painting"))


def test_priors_say_which_classes_stand_square_to_their_walls(tmp_path):
    # the bed, nightstand and painting stand square to the walls; an armchair in the middle at any angle
    rooms = _hanging_rooms(16, seed=3)
    rng = np.random.default_rng(4)
    for room in rooms:
        room.objects.append(PlacedObject("arm#1", "armchair", [2.0, 0, 2.5], float(rng.uniform(-np.pi, np.pi)), [0.8, 0.8, 0.8]))
    p = LayoutPriors(seed=0).fit(rooms, corpus="synthetic")
    assert p.stands_square("cat:bed") and p.stands_square("cat:nightstand") and p.stands_square("cat:painting")
    assert not p.stands_square("cat:armchair") and not p.stands_square("cat:no such class")
    assert LayoutPriors.load(p.save(tmp_path / "pr")).stands_square("cat:bed")


def test_a_painting_box_hangs_on_a_wall_at_its_class_height():
    from synthesis.online.arrange import Arranger
    from synthesis.online.mounting import off_wall

    p = LayoutPriors(seed=0).fit(_hanging_rooms(), corpus="synthetic")
    arr = Arranger(p)
    room = Room("test/room", [[0, 0], [4.5, 0], [4.5, 4.0], [0, 4.0]])
    items = arr.resolve(["bed", "painting", "nightstand", "microwave"])
    assert items[1].elevation == pytest.approx(p.mounting_height("cat:painting"))
    assert items[3].elevation == 0.0
    got = arr.arrange(room, items, seed=0)
    assert got.positions[1, 1] == pytest.approx(items[1].elevation)
    hung = np.array([False, True, False, False])
    assert off_wall(got.positions, got.yaws, np.stack([it.size for it in items]), hung, room.floor)[1] < 0.01
    assert got.summary()["objects"][1]["borrowed"] == {"elevation": "cat:painting"}


def test_a_lamp_with_no_nightstand_stands_on_a_top_the_corpus_puts_other_things_on(monkeypatch):
    # the corpus: lamps on nightstands beside beds, and dressers against a side wall carrying a vase;
    # a lamp's templates with a bed and a dresser put it beside them, so such a list put it on the floor
    from synthesis.online.arrange import Arranger

    rng = np.random.default_rng(5)
    rooms = []
    for r in range(30):
        w, d = rng.uniform(4.0, 5.5), rng.uniform(4.0, 5.5)
        bx, dz = rng.uniform(1.2, w - 1.2), rng.uniform(1.0, d - 1.0)
        j = rng.normal(0, 0.02, 4)
        objs = [PlacedObject("bed#1", "bed", [bx, 0, 1.0], 0.0, [1.6, 0.5, 2.0]),
                PlacedObject("ns#1", "nightstand", [bx + 1.1 + j[0], 0, 0.25 + j[1]], 0.0, [0.4, 0.5, 0.4]),
                PlacedObject("lamp#1", "desk lamp", [bx + 1.1 + j[0] + j[2] / 2, 0.5, 0.25 + j[1] + j[3] / 2], 0.0, [0.2, 0.4, 0.2]),
                PlacedObject("dr#1", "dresser", [0.25, 0, dz], np.pi / 2, [1.0, 0.8, 0.5]),
                PlacedObject("vase#1", "vase", [0.25 + j[2], 0.8, dz + j[3] * 5], np.pi / 2, [0.15, 0.3, 0.15])]
        rooms.append(Room(f"synthetic/lamps{r}", [[0, 0], [w, 0], [w, d], [0, d]], objects=objs))
    p = LayoutPriors(seed=0).fit(rooms, corpus="synthetic")
    assert p.stands_on_tops("cat:desk lamp") and p.stands_on_tops("cat:vase") and not p.stands_on_tops("cat:bed")
    assert {"cat:nightstand", "cat:dresser"} <= set(p.support_classes()) and "cat:bed" not in p.support_classes()
    room = Room("test/room", [[0, 0], [4.5, 0], [4.5, 4.0], [0, 4.0]])
    items = ["bed:1.6x0.5x2.0", "desk lamp:0.2x0.4x0.2", "dresser:1.0x0.8x0.5"]
    for seed in (0, 1):
        got = Arranger(p).arrange(room, items, seed=seed)
        assert got.room.objects[1].extra.get("on") == 2 and got.positions[1, 1] == pytest.approx(0.8)
    monkeypatch.setattr(LayoutPriors, "stands_on_tops", lambda self, key, **kw: False)
    got = Arranger(p).arrange(room, items, seed=0)
    assert "on" not in got.room.objects[1].extra and got.positions[1, 1] == pytest.approx(0.0)


def test_top_fallbacks_relate_an_unrelated_carrier_with_a_template_on_its_top():
    from synthesis.online.supports import top_fallbacks
    from synthesis.online.groups import TemplateLookup

    class Priors:  # lamps stand on tops, dressers and desks carry things; the priors relate nothing
        def stands_on_tops(self, key):
            return key == "cat:desk lamp"

        def support_classes(self):
            return ["cat:desk", "cat:dresser"]

        def template(self, a, b):
            return None

        def typical_size(self, key):
            return None

    keys = ["cat:bed", "cat:desk lamp", "cat:dresser", "cat:desk"]
    sizes = np.array([[1.6, 0.5, 2.0], [0.2, 0.4, 0.2], [1.0, 0.8, 0.5], [0.15, 0.75, 0.15]])  # the desk's top is too small
    adj = np.zeros((4, 4), dtype=bool)
    got_adj, templates, rest = top_fallbacks(keys, sizes, adj, TemplateLookup(keys, Priors(), {}, None), Priors())
    assert np.argwhere(got_adj).tolist() == [[1, 2], [2, 1]] and np.argwhere(rest).tolist() == [[1, 2]]
    assert list(templates) == [("cat:dresser", "cat:desk lamp")]
    np.testing.assert_allclose(templates[("cat:dresser", "cat:desk lamp")], [[0.0, 0.8, 0.0, 0.0]])
    # an object with a mounting height of its own is left alone
    got_adj, templates, rest = top_fallbacks(keys, sizes, adj, TemplateLookup(keys, Priors(), {}, None), Priors(),
                                             mounted=np.array([False, True, False, False]))
    assert not got_adj.any() and not templates and not rest.any()


def test_a_sofa_is_related_to_the_dresser_carrying_the_tv_it_faces():
    from synthesis.online.supports import attach_supported, carried_templates
    from synthesis.online.groups import TemplateLookup

    class Priors:  # no templates of their own: the test's are the caller's
        def template(self, a, b):
            return None

        def typical_size(self, key):
            return None

    rng = np.random.default_rng(0)
    on_dresser = np.c_[rng.normal(0, 0.05, 20), np.full(20, 0.8), rng.normal(0, 0.03, 20), rng.normal(0, 0.05, 20)]
    facing = np.c_[rng.normal(0, 0.3, 20), np.full(20, 0.8), rng.uniform(2.0, 4.0, 20), np.pi + rng.normal(0, 0.1, 20)]
    anyhow = np.c_[rng.normal(0, 0.3, 20), np.full(20, 0.8), rng.uniform(2.0, 4.0, 20), rng.uniform(-np.pi, np.pi, 20)]
    keys = ["cat:sofa", "cat:dresser", "cat:tv", "cat:armchair"]
    sizes = np.array([[2.0, 0.8, 0.9], [1.0, 0.8, 0.5], [0.9, 0.6, 0.2], [0.8, 0.8, 0.8]])
    adj = np.zeros((4, 4), dtype=bool)
    adj[2, [0, 1, 3]] = adj[[0, 1, 3], 2] = True
    tpl = {("cat:dresser", "cat:tv"): on_dresser, ("cat:sofa", "cat:tv"): facing, ("cat:armchair", "cat:tv"): facing}
    got = carried_templates(keys, sizes, adj, TemplateLookup(keys, Priors(), {}, tpl))
    # the largest partner facing it from across the room: the sofa, not the armchair; at floor level
    assert list(got) == [("cat:sofa", "cat:dresser")]
    np.testing.assert_allclose(got[("cat:sofa", "cat:dresser")][:, [0, 2, 3]], facing[:, [0, 2, 3]])
    assert (got[("cat:sofa", "cat:dresser")][:, 1] == 0).all()
    look = TemplateLookup(keys, Priors(), {}, {**tpl, **got})
    out, on, top = attach_supported(adj, sizes, look, np.random.default_rng(0))
    assert on[2] == 1 and top[2] and out[0, 1] and out[1, 0] and not out[3, 1]  # the TV on the dresser, the sofa facing it
    # unless something hangs on the wall by that dresser (a radiator): the sofa would pull it off its wall
    keys5, sizes5 = keys + ["cat:radiator"], np.vstack([sizes, [[0.6, 0.6, 0.1]]])
    adj5 = np.zeros((5, 5), dtype=bool)
    adj5[:4, :4] = adj
    adj5[4, 1] = adj5[1, 4] = True
    behind = np.c_[rng.normal(0, 0.1, 20), np.full(20, 0.3), np.full(20, -0.3), np.zeros(20)]
    look5 = TemplateLookup(keys5, Priors(), {}, {**tpl, **got, ("cat:dresser", "cat:radiator"): behind})
    out5, on5, top5 = attach_supported(adj5, sizes5, look5, np.random.default_rng(0), mounted=[False] * 4 + [True])
    assert on5[4] == 1 and not top5[4] and on5[2] == 1 and top5[2] and not out5[0, 1]
    # a partner whose samples turn it any way (a plant), or one beside it, carries nothing; nor does a mounted object
    tpl[("cat:sofa", "cat:tv")] = tpl[("cat:armchair", "cat:tv")] = anyhow
    assert carried_templates(keys, sizes, adj, TemplateLookup(keys, Priors(), {}, tpl)) == {}
    near = facing.copy()
    near[:, 2] = 0.9
    tpl[("cat:sofa", "cat:tv")] = near
    assert carried_templates(keys, sizes, adj, TemplateLookup(keys, Priors(), {}, tpl)) == {}
    tpl[("cat:sofa", "cat:tv")] = facing
    assert carried_templates(keys, sizes, adj, TemplateLookup(keys, Priors(), {}, tpl), mounted=[False, False, True, False]) == {}


def test_the_view_from_a_sofa_to_its_tv_is_a_band_between_them():
    from synthesis.online.views import SIGHT_HEIGHTS, sight_line

    sofa, dresser = np.array([2.0, 0.8, 0.9]), np.array([1.0, 0.8, 0.5])
    y0, y1, poly = sight_line(np.array([1.0, 0.0, 1.0]), 0.0, sofa, np.array([1.0, 0.0, 4.0]), dresser)
    assert (y0, y1) == SIGHT_HEIGHTS and y0 > 0.5 > 0.45  # a coffee table stands below it
    band = shapely.Polygon(poly)
    assert band.is_valid and band.area > 0
    assert np.allclose(band.bounds, [0.5, 1.45, 1.5, 3.5])  # front edge to the dresser's near edge, the dresser's width
    # turned a quarter (the sofa facing +x): the band turns with it; behind the sofa there is none
    _, _, turned = sight_line(np.array([1.0, 0.0, 1.0]), np.pi / 2, sofa, np.array([4.0, 0.0, 1.0]), dresser)
    assert np.allclose(shapely.Polygon(turned).bounds, [1.45, 0.5, 3.5, 1.5])
    assert sight_line(np.array([1.0, 0.0, 1.0]), 0.0, sofa, np.array([1.0, 0.0, -2.0]), dresser) is None


def test_view_faults_say_whether_a_sofa_faces_its_tv_stand_and_what_stands_between():
    from synthesis.online.views import faces, view_faults

    # sofa 0 at the origin facing +z, stand 1 3 m ahead, the TV 2 on the stand, a coffee table 3 and a
    # plant 4 between them, an armchair 5 to the side
    pos = np.array([[0, 0, 0], [0, 0, 3.0], [0, 0.6, 3.0], [0, 0, 1.5], [0.3, 0, 1.8], [2.0, 0, 1.5]], float)
    sizes = np.array([[2.0, 0.9, 0.9], [1.2, 0.6, 0.5], [1.0, 0.6, 0.1], [1.0, 0.45, 0.6], [0.4, 1.0, 0.4], [0.8, 0.9, 0.8]])
    yaw = np.array([0.0, np.pi, np.pi, 0.0, 0.0, -np.pi / 2])
    heights = np.array([0, 0, 0.6, 0, 0, 0], float)
    on = np.array([-1, -1, 1, -1, -1, -1])
    assert view_faults(pos, yaw, sizes, heights, [(0, 1)], on) == [("blocked", [4])]  # not the TV, not the low table
    pos[4] = [0.77, 0, 1.8]  # the plant reaching 3 cm into the view (its edge at x 0.6): still clear
    assert view_faults(pos, yaw, sizes, heights, [(0, 1)], on) == [None]
    turned = yaw.copy()
    turned[0] = np.radians(40)  # the stand 40 degrees off the sofa's front
    assert view_faults(pos, turned, sizes, heights, [(0, 1)], on) == [("not facing", [])]
    assert view_faults(pos, yaw, sizes, heights, [], on) == []
    # a carried template faces when at least half its samples lie within 30 degrees of q's front
    ahead = np.array([[0.0, 0.0, 3.0, np.pi]] * 3 + [[3.0, 0.0, 0.5, 0.0]] * 3)
    assert faces(ahead) and not faces(ahead[2:]) and not faces(np.zeros((0, 4)))


def _plant_rooms(n_rooms=30, on_floor=12, seed=5):
    """Rooms with a table in the middle and a plant: on the table in most, on the floor against a
    wall in ``on_floor`` of them."""
    rng = np.random.default_rng(seed)
    rooms = []
    for r in range(n_rooms):
        w, d = rng.uniform(3.5, 5.0), rng.uniform(3.5, 5.0)
        table = PlacedObject("table#1", "dining table", [w / 2, 0, d / 2], 0.0, [1.2, 0.75, 0.8])
        if r < on_floor:
            plant = PlacedObject("plant#1", "plant", [rng.uniform(0.5, w - 0.5), 0, 0.16], 0.0, [0.3, 1.0, 0.3])
        else:
            plant = PlacedObject("plant#1", "plant", [w / 2, 0.75, d / 2], 0.0, [0.3, 0.4, 0.3])
        rooms.append(Room(f"synthetic/plant{r}", [[0, 0], [w, 0], [w, d], [0, d]], objects=[table, plant]))
    return rooms


def test_a_class_floor_pose_comes_from_its_instances_on_the_floor():
    # 12 of 30 plants stand on the floor against a wall, the others on a table mid-room: a plant
    # placed on the floor goes against a wall (the tabletop ones say nothing about the floor)
    wp = LayoutPriors(seed=0).fit(_plant_rooms(), corpus="synthetic").wall_prior("cat:plant")
    assert wp["n"] == 30 and wp["n_floor"] == 12
    assert wp["against_wall"] == 1.0 and wp["on_top"] == pytest.approx(18 / 30)
    # with fewer floor instances than MIN_FLOOR the floor pose is learned from all of them
    few = LayoutPriors(seed=0).fit(_plant_rooms(on_floor=4), corpus="synthetic").wall_prior("cat:plant")
    assert few["n_floor"] == 4 and few["against_wall"] == pytest.approx(4 / 30)
