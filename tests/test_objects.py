"""Tests of the object catalogue: its content, and how the objects behave in real pybullet."""

import math

import numpy as np
import pybullet as p
import pytest

from executive.robot.site import CLASSES
from executive.world.catalogue.objects import (
    BENCHMARK,
    MACHINE_SHOP,
    ObjectSpec,
    Part,
    by_id,
    spawn,
)
from executive.world.catalogue.shapes import MAX_PARTS
from executive.world.oracle.grasp_truth import judge
from executive.world.oracle.heap import Heap

ALL = MACHINE_SHOP + BENCHMARK
GRIPPER_OPENING_M = 0.135
PAYLOAD_KG = 1.2
TIME_STEP_S = 1 / 240


@pytest.fixture
def client():
    """A DIRECT pybullet client with gravity and a floor plane at z = 0."""
    c = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=c)
    p.setTimeStep(TIME_STEP_S, physicsClientId=c)
    plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c),
                              physicsClientId=c)
    p.changeDynamics(plane, -1, lateralFriction=1.0, physicsClientId=c)
    yield c
    p.disconnect(c)


# -- content ---------------------------------------------------------------------------------


def test_machine_shop_has_eight_of_each_class():
    assert len(MACHINE_SHOP) == 40
    for cls in CLASSES:
        assert sum(s.cls == cls for s in MACHINE_SHOP) == 8, cls
    assert all(s.level is None for s in MACHINE_SHOP)


def test_benchmark_has_ten_eight_seven_per_level():
    assert len(BENCHMARK) == 25
    assert [sum(s.level == lvl for s in BENCHMARK) for lvl in (1, 2, 3)] == [10, 8, 7]
    assert all(s.cls is None for s in BENCHMARK)


def test_ids_are_unique_and_found():
    ids = [s.id for s in ALL]
    assert len(set(ids)) == len(ids)
    assert all(by_id(i) is s for i, s in zip(ids, ALL, strict=True))


WALL_GRIPPED = ("l2_ring", "l2_horseshoe")
"""Wider every way than the throw less a 10 mm margin: only their wall can be gripped."""


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.id)
def test_within_gripper_throw_and_payload(spec: ObjectSpec):
    _, _, height = spec.size_m()
    if spec.id in WALL_GRIPPED:
        assert spec.min_width_m > GRIPPER_OPENING_M - 0.01  # no room to close the jaws about
    else:
        assert spec.min_width_m < 0.12 < GRIPPER_OPENING_M
    assert 0 < spec.mass_kg <= PAYLOAD_KG
    assert height >= (0.003 if spec.level == 3 else 0.008)
    assert len(spec.parts) <= MAX_PARTS


@pytest.mark.parametrize("object_id", WALL_GRIPPED)
def test_objects_wider_than_the_throw_have_a_grasp_across_their_wall(object_id):
    # Grasps on a 5 mm grid over the footprint, eight jaw directions, judged by the ray casts
    # that label the training data: some hold (across the wall, a finger inside).
    spec = by_id(object_id)
    with Heap([spec], np.random.default_rng(0), settle_s=0.2,
              placements=[(0.0, 0.0, 0.0)]) as heap:
        (body,) = heap.bodies
        lo, hi = spec.bounds()
        xs, ys = np.meshgrid(np.arange(lo[0], hi[0], 0.005), np.arange(lo[1], hi[1], 0.005))
        grasps = [(x, y, 0.6 * spec.size_m()[2], t) for x, y in zip(xs.ravel(), ys.ravel(),
                                                                    strict=True)
                  for t in np.linspace(0, np.pi, 8, endpoint=False)]
        com = {body: heap.position(body)}
        mass = {body: heap.mass(body)}
        held = judge(heap, np.array(grasps), com, mass).success
    assert held.sum() >= 10


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.id)
def test_mass_fits_size_and_material(spec: ObjectSpec):
    density = spec.mass_kg / spec.volume_m3()
    assert 30 <= density <= 9000, density  # from foam sponge to solid steel
    assert 0.2 <= spec.friction <= 1.2


def test_classes_are_told_apart_by_colour():
    for spec in MACHINE_SHOP:
        others = [s for s in MACHINE_SHOP if s is not spec]
        same = min(math.dist(spec.rgba[:3], s.rgba[:3]) for s in others if s.cls == spec.cls)
        other = min(math.dist(spec.rgba[:3], s.rgba[:3]) for s in others if s.cls != spec.cls)
        assert same < other and other > 0.15, spec.id


def test_unknown_id_names_a_close_match():
    with pytest.raises(KeyError, match="screwdriver_1"):
        by_id("screwdriver1")


def test_bad_parts_and_specs_are_refused():
    with pytest.raises(ValueError):
        Part("cone", (0.01, 0.02))
    with pytest.raises(ValueError):
        Part("cylinder", (0.01,))
    box = Part("box", (0.01, 0.01, 0.01))
    with pytest.raises(ValueError):
        ObjectSpec("x", "x", None, None, (box,), 0.1, 0.5, (1, 1, 1, 1))
    with pytest.raises(ValueError):
        ObjectSpec("x", "x", "tool", None, (box,) * (MAX_PARTS + 1), 0.1, 0.5, (1, 1, 1, 1))


def test_size_accounts_for_rotation():
    part = Part("box", (0.05, 0.01, 0.002), rpy=(0, 0, math.pi / 2))
    spec = ObjectSpec("x", "x", "scrap", None, (part,), 0.1, 0.5, (1, 1, 1, 1))
    assert spec.size_m() == pytest.approx((0.02, 0.1, 0.004))
    assert spec.min_width_m == pytest.approx(0.02)


# -- physics ---------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.id)
def test_spawned_object_matches_its_size_and_rests_on_the_floor(client: int, spec: ObjectSpec):
    body = spawn(client, spec, (0.3, -0.2, 0.0))
    lo, hi = p.getAABB(body, physicsClientId=client)
    extents = [h - lw for lw, h in zip(lo, hi, strict=True)]
    if spec.mesh is None:
        assert extents == pytest.approx(spec.size_m(), abs=3e-3)
        assert lo[2] == pytest.approx(0.0, abs=1e-3)
    else:
        # Convex pieces carry pybullet's collision margin (about 1 mm outside the surface),
        # and a turned piece's box is looser than the piece.
        assert all(0 < e - s < 0.012 for e, s in zip(extents, spec.size_m(), strict=True))
        assert lo[2] < 0 < lo[2] + 0.006
    start = p.getBasePositionAndOrientation(body, physicsClientId=client)[0]
    for _ in range(round(1 / TIME_STEP_S)):
        p.stepSimulation(physicsClientId=client)
    end = p.getBasePositionAndOrientation(body, physicsClientId=client)[0]
    linear, angular = p.getBaseVelocity(body, physicsClientId=client)
    assert p.getAABB(body, physicsClientId=client)[0][2] == pytest.approx(0.0, abs=0.01)
    assert math.dist(start[:2], end[:2]) < 0.03
    assert math.hypot(*linear) < 0.01 and math.hypot(*angular) < 0.1


def test_spawn_applies_pose_and_overrides(client: int):
    spec = by_id("l1_cuboid")  # 80 x 50 x 30 mm
    body = spawn(client, spec, (0.5, 0.1, 0.2), math.pi / 2, mass_kg=0.3, friction=0.8)
    lo, hi = p.getAABB(body, physicsClientId=client)
    assert [h - lw for lw, h in zip(lo, hi, strict=True)] == pytest.approx((0.05, 0.08, 0.03))
    assert lo[2] == pytest.approx(0.2)
    assert p.getBasePositionAndOrientation(body, physicsClientId=client)[0] == pytest.approx(
        (0.5, 0.1, 0.215))
    info = p.getDynamicsInfo(body, -1, physicsClientId=client)
    assert info[0] == pytest.approx(0.3) and info[1] == pytest.approx(0.8)
    assert info[6] > 0 and info[7] > 0  # rolling and spinning friction
    assert len(p.getVisualShapeData(body, physicsClientId=client)) == len(spec.parts)


def test_spawn_moves_the_centre_of_mass(client: int):
    body = spawn(client, by_id("l1_cube"), (0.0, 0.0, 0.0), math.pi / 2,
                 com_offset=(0.01, 0.0, 0.0))
    assert p.getBasePositionAndOrientation(body, physicsClientId=client)[0] == pytest.approx(
        (0.0, 0.01, 0.025))
    assert p.getAABB(body, physicsClientId=client)[0][2] == pytest.approx(0.0)


def test_spawn_refuses_bad_arguments(client: int):
    spec = by_id("l1_cube")
    with pytest.raises(ValueError):
        spawn(client, spec, (0.0, 0.0))
    with pytest.raises(ValueError):
        spawn(client, spec, (0.0, 0.0, 0.0), mass_kg=0.0)
    with pytest.raises(ValueError):
        spawn(client, spec, (0.0, 0.0, 0.0), friction=-0.1)
