"""Mesh objects: swept shapes, their convex pieces, resting poses, the committed hand-made meshes
and the fixed selection from pybullet's random set."""

import json
import math

import numpy as np
import pybullet as p
import pytest

from executive.world.catalogue import handmade, random_set
from executive.world.catalogue.meshes import (
    Mesh,
    generated_obj,
    hull_piece,
    piece_volume,
    read_obj,
    stable_rotation,
    sweep,
    write_obj,
)
from executive.world.catalogue.objects import BENCHMARK, by_id
from executive.world.catalogue.shapes import spawn


def surface_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6)


def test_a_straight_sweep_is_a_box_of_its_width_height_and_length():
    (surface, pieces) = sweep([(0.0, 0.0), (0.1, 0.0)], 0.02, 0.01)
    assert surface_volume(*surface) == pytest.approx(0.1 * 0.02 * 0.01)
    assert surface[0].min(axis=0) == pytest.approx([0.0, -0.01, 0.0])
    assert surface[0].max(axis=0) == pytest.approx([0.1, 0.01, 0.01])
    assert len(pieces) == 1


@pytest.mark.parametrize("name", sorted(handmade.SHAPES))
def test_hand_made_pieces_fill_the_surface_exactly(name):
    surfaces, pieces = handmade.SHAPES[name]()
    seen = sum(surface_volume(*s) for s in surfaces)
    assert seen > 0  # triangles face outwards
    held = sum(piece_volume(v)[0] for v, _ in pieces)
    # The boss of the hook overlaps its shank by a sliver; swept bands match to rounding.
    assert held == pytest.approx(seen, rel=0.01)


def test_a_ring_sweep_has_the_area_of_its_annulus():
    points = np.column_stack([np.cos(a := np.linspace(0, 2 * np.pi, 96, endpoint=False)),
                              np.sin(a)]) * 0.05
    surface, pieces = sweep(points, 0.01, 0.02, closed=True)
    annulus = math.pi * (0.055**2 - 0.045**2) * 0.02
    assert surface_volume(*surface) == pytest.approx(annulus, rel=0.01)
    assert len(pieces) == 96


def test_the_committed_hand_made_meshes_are_what_the_code_builds(tmp_path, capsys):
    from pathlib import Path

    from executive.cli import main

    assert main(["world", "meshes", "--out", str(tmp_path), "--json"]) == 0
    built = [Path(p) for p in json.loads(capsys.readouterr().out)["written"]]
    assert len(built) == 2 * len(handmade.SHAPES)
    for path in built:
        assert path.read_bytes() == (handmade.MESH_DIR / path.name).read_bytes(), path.name


def test_an_obj_round_trips_through_its_pieces(tmp_path):
    cube = hull_piece(np.array([(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)],
                               dtype=float))
    write_obj(tmp_path / "two.obj", [cube, (cube[0] + 2.0, cube[1])])
    pieces = read_obj(tmp_path / "two.obj", scale=0.5)
    assert len(pieces) == 2
    assert [piece_volume(v)[0] for v, _ in pieces] == pytest.approx([0.125, 0.125])
    assert piece_volume(pieces[1][0])[1] == pytest.approx([1.25, 1.25, 1.25])


def test_generated_files_are_named_by_their_content(tmp_path, monkeypatch):
    monkeypatch.setenv("EXECUTIVE_CACHE", str(tmp_path))
    a = sweep([(0.0, 0.0), (0.1, 0.0)], 0.02, 0.01)[1]
    b = sweep([(0.0, 0.0), (0.1, 0.0)], 0.02, 0.012)[1]
    assert generated_obj(a) == generated_obj(a) != generated_obj(b)
    assert str(tmp_path) in generated_obj(a)


def test_a_tilted_slab_is_turned_onto_its_broad_face():
    slab = np.array([(x, y, z) for x in (-0.05, 0.05) for y in (-0.03, 0.03)
                     for z in (-0.005, 0.005)])
    tilt = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)  # broad face now vertical
    turned = slab @ tilt.T
    rotation = stable_rotation(turned, turned.mean(axis=0))
    resting = turned @ rotation.T
    assert np.ptp(resting[:, 2]) == pytest.approx(0.01)


def test_the_random_set_selection_is_fixed_and_never_shared_with_training():
    # The rule was fixed before any policy was measured on it: a change here is a new benchmark.
    assert random_set.benchmark_indices() == (0, 2, 4, 5)
    training = random_set.training_indices()
    assert len(training) > 100
    assert not set(training) & set(random_set.benchmark_indices())
    assert min(training) >= random_set.TRAINING_START
    for index in random_set.benchmark_indices():
        geometry = random_set.scaled_mesh(index).geometry()
        extent = geometry.hi - geometry.lo
        assert max(extent[:2]) == pytest.approx(random_set.LENGTH_M)
        assert extent[2] <= random_set.MAX_HEIGHT_M
    assert random_set.scaled_mesh(1) is None  # a mesh the rule leaves out


def test_benchmark_level_three_is_meshes_and_level_two_has_the_centroid_defeaters():
    assert all(s.mesh is not None for s in BENCHMARK if s.level == 3)
    level2 = {s.id for s in BENCHMARK if s.level == 2}
    assert {"l2_ring", "l2_horseshoe", "l2_mallet", "l2_bracket"} <= level2


def test_the_mallets_mass_sits_in_its_steel_head():
    mallet = by_id("l2_mallet")
    head_x = max(q.pos[0] for q in mallet.parts)
    assert mallet.com_offset[0] > 0.025
    assert mallet.com_offset[0] == pytest.approx(head_x, abs=0.01)
    client = p.connect(p.DIRECT)
    try:
        body = spawn(client, mallet, (0.0, 0.0, 0.0))
        com = np.array(p.getBasePositionAndOrientation(body, physicsClientId=client)[0])
        lo, hi = p.getAABB(body, physicsClientId=client)
        footprint_centre = (np.array(lo) + np.array(hi)) / 2
        assert com[0] - footprint_centre[0] > 0.05  # 50 mm and more towards the head
    finally:
        p.disconnect(client)


def test_a_ray_down_the_middle_of_the_ring_meets_only_the_floor():
    client = p.connect(p.DIRECT)
    try:
        body = spawn(client, by_id("l2_ring"), (0.0, 0.0, 0.0))
        centre = p.rayTest([0, 0, 1], [0, 0, -0.1], physicsClientId=client)[0]
        wall = p.rayTest([0.068, 0, 1], [0.068, 0, -0.1], physicsClientId=client)[0]
    finally:
        p.disconnect(client)
    assert centre[0] == -1
    assert wall[0] == body and wall[3][2] == pytest.approx(0.018, abs=0.0025)


def test_a_mesh_without_faces_is_refused(tmp_path):
    (tmp_path / "empty.obj").write_text("# nothing\n")
    with pytest.raises(ValueError, match="empty.obj"):
        Mesh(str(tmp_path / "empty.obj"), str(tmp_path / "empty.obj")).geometry()


def test_training_heaps_draw_every_adversarial_kind_and_none_of_the_benchmark(tmp_path,
                                                                              monkeypatch):
    from executive.world.oracle.heap import Heap, heap_objects
    from executive.world.oracle.training_shapes import KINDS, random_adversarial

    monkeypatch.setenv("EXECUTIVE_CACHE", str(tmp_path))
    rng = np.random.default_rng(5)
    shapes = [random_adversarial(rng, k) for k in range(60)]
    assert {s.name.split()[-1] for s in shapes} == set(KINDS)
    assert all(max(s.size_m()[:2]) < 0.2 and 0.005 < s.size_m()[2] < 0.06 for s in shapes)
    drawn = heap_objects(200, np.random.default_rng(1))
    benchmark = {s.id for s in BENCHMARK}
    assert not benchmark & {s.id for s in drawn}
    assert any(s.id.startswith("random_mesh_") for s in drawn)
    # A heap of one of each kind settles with every object still on the floor near the heap.
    one_each = [next(s for s in shapes if s.name.endswith(kind)) for kind in KINDS]
    with Heap(one_each, np.random.default_rng(0)) as heap:
        assert len(heap.bodies) >= len(KINDS) - 1
        assert all(heap.position(b)[2] < 0.08 for b in heap.bodies)
