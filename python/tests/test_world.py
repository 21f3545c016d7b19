import numpy as np
import pytest

import skyguide


def test_load_by_name_gives_sections_as_attributes(root):
    w = skyguide.World.load("narrow_gap.ron")
    assert w.name == "narrow_gap"
    assert w.formation.followers == 5
    assert w.formation["r_max"] == 8.0
    assert w.planner.v_max == 3.5
    assert w.mission.goal == [190.0, 70.0]
    # the same world by path
    assert skyguide.World.load(root / "worlds" / "narrow_gap.ron").spec == w.spec
    obstacles = w.obstacle_array()
    assert obstacles.shape == (4, 7)
    assert obstacles[:, 0].tolist() == [0.0, 0.0, 1.0, 1.0]  # two cylinders, two boxes
    slots, edges = w.formation_template()
    assert slots.shape == (6, 2) and (slots[0] == 0).all()
    assert len(edges) == 2 * 6 - 3  # minimally rigid: 2n - 3 edges


def test_a_changed_copy_is_validated_again():
    w = skyguide.World.load("narrow_gap")
    six = w.with_changes(formation={"followers": 6})
    assert six.formation.followers == 6 and w.formation.followers == 5
    assert six.formation.r_max == 8.0  # nested sections merge
    with pytest.raises(skyguide.WorldFileError) as e:
        w.with_changes(planner={"v_max": -1.0})
    assert e.value.field == "planner.v_max"
    assert "v_max" in str(e.value)


def test_a_bad_file_names_its_file_line_and_field(tmp_path, root):
    text = (root / "worlds" / "narrow_gap.ron").read_text()
    bad = tmp_path / "bad.ron"
    bad.write_text(text.replace("safety_distance: 1.5", "safety_distance: -1.5"))
    with pytest.raises(skyguide.WorldFileError) as e:
        skyguide.World.load(bad)
    err = e.value
    assert err.path == str(bad)
    assert err.field == "formation.safety_distance"
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "safety_distance" in l)
    assert err.line == line
    assert str(bad) in str(err)


def test_a_parse_error_and_a_missing_file():
    with pytest.raises(skyguide.WorldFileError) as e:
        skyguide.World.from_str("World(\n  name: 3,\n)", "typo.ron")
    assert e.value.path == "typo.ron" and e.value.line == 2
    with pytest.raises(skyguide.WorldFileError) as e:
        skyguide.World.load("no_such_world.ron")
    assert "not found" in str(e.value)


def test_a_swarm_world_gives_its_shape_and_grown_graph():
    w = skyguide.World.load("swarm_forest")
    assert w.formation.shape == "Lattice" and w.formation.followers == 20
    slots, edges = w.formation_template()
    assert slots.shape == (21, 2) and len(edges) == 2 * 21 - 3
    d = np.hypot(*(slots[1:, None, :] - slots[None, 1:, :]).transpose(2, 0, 1))
    assert d[~np.eye(20, dtype=bool)].min() > 3.0  # the lattice's 3.02 m
    ring = w.with_changes(formation={"shape": "Rings"})
    assert ring.formation.shape == "Rings"
    with pytest.raises(skyguide.WorldFileError) as e:
        w.with_changes(formation={"shape": {"Slots": [[1.0, 0.0]]}})
    assert e.value.field == "formation.shape"
