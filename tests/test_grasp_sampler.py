"""The antipodal sampler, its two ways of lowering a grasp, crops and the true grasp labels, on
real pybullet scenes and renders."""

import numpy as np
import pytest

from executive.robot.camera import XTION, project
from executive.skills.control import GraspPose
from executive.skills.grasping.depth_frame import DepthFrame, Edges, image_grasps, outline_edges
from executive.skills.grasping.gqcnn import CROP_PX, crops
from executive.skills.grasping.planner import MIN_TCP_HEIGHT_M
from executive.skills.grasping.sampler import DepthOffsetSampler, HeightOffsetSampler
from executive.world.catalogue.shapes import box, make_spec
from executive.world.oracle.grasp_truth import REASONS, judge
from executive.world.oracle.heap import Heap, look_at
from executive.world.reality import NOMINAL

LONG_BOX = make_spec("test_long_box", "long box", (box(0.05, 0.02, 0.03),), 0.1, 0.6,
                     (0.8, 0.2, 0.2), cls="box")
SHEET = make_spec("test_sheet", "sheet", (box(0.05, 0.035, 0.0015),), 0.05, 0.4,
                  (0.2, 0.6, 0.6), cls="scrap")
SMALL_BOX = make_spec("test_small_box", "small box", (box(0.02, 0.02, 0.02),), 0.05, 0.6,
                      (0.2, 0.8, 0.2), cls="box")


def tilted_camera(tilt_deg: float, distance: float = 0.9) -> np.ndarray:
    """A camera at -x looking at the origin, ``tilt_deg`` from vertical."""
    t = np.deg2rad(tilt_deg)
    return look_at(np.array([-distance * np.sin(t), 0.0, distance * np.cos(t)]), np.zeros(3))


def frame_of(heap: Heap, T: np.ndarray) -> DepthFrame:
    depth, _ = heap.view(T, NOMINAL)
    return DepthFrame(depth, XTION, T)


def truth(heap: Heap):
    return ({b: heap.position(b) for b in heap.bodies}, {b: heap.mass(b) for b in heap.bodies})


@pytest.fixture(scope="module")
def long_box():
    heap = Heap([LONG_BOX], np.random.default_rng(0), settle_s=0.2, placements=[(0, 0, 0)])
    yield heap
    heap.close()


@pytest.mark.parametrize("sampler", [HeightOffsetSampler(), DepthOffsetSampler()],
                         ids=["dexnet_mm", "dexnet4"])
def test_sampler_finds_antipodal_pairs_across_a_box(long_box, sampler):
    frame = frame_of(long_box, tilted_camera(12.0))
    grasps = sampler.sample(frame, 50, np.random.default_rng(1))
    assert len(grasps) >= 20
    centres = np.array([[g.x, g.y] for g in grasps])
    assert np.all(np.abs(centres[:, 0]) < 0.06) and np.all(np.abs(centres[:, 1]) < 0.03)
    # Jaws close across the box's sides: along x (100 mm) or along y (40 mm).
    angle = np.abs((np.array([g.theta for g in grasps]) + np.pi / 2) % np.pi - np.pi / 2)
    assert np.all((angle < np.deg2rad(30)) | (angle > np.deg2rad(60)))


@pytest.mark.parametrize("tilt", [0.0, 15.0])
def test_sampler_finds_no_pair_on_a_flat_floor(tilt):
    with Heap([], np.random.default_rng(0), settle_s=0.0) as heap:
        frame = frame_of(heap, tilted_camera(tilt))
        for sampler in (HeightOffsetSampler(), DepthOffsetSampler()):
            assert sampler.sample(frame, 50, np.random.default_rng(0)) == []


def test_height_offset_lowers_in_the_world_where_the_depth_offset_collides():
    # A T: a stem along x, and beyond it (away from the camera) a crossbar as wide as the open
    # jaws. The reference grasp closes across the stem 25 mm short of the crossbar.
    tee = make_spec("test_tee", "tee", (box(0.04, 0.02, 0.02, (0.0, 0.0, 0.0)),
                                        box(0.01, 0.07, 0.02, (0.06, 0.0, 0.0))),
                    0.2, 0.6, (0.5, 0.5, 0.9), cls="tool")
    with Heap([tee], np.random.default_rng(0), settle_s=0.2, placements=[(0, 0, 0)]) as heap:
        frame = frame_of(heap, tilted_camera(35.0))
        # The centroid lies 28 mm from the stem's centre towards the crossbar (by volume).
        stem_x = heap.position(heap.bodies[0])[0] - 0.06 * 112 / 240
        contacts = np.array([[stem_x + 0.025, -0.02, 0.04], [stem_x + 0.025, 0.02, 0.04]])
        camera = frame.camera_points(contacts)
        edges = Edges(project(camera, frame.intrinsics), np.array([[0.0, -1.0], [0.0, 1.0]]),
                      camera[:, 2])
        rng = np.random.default_rng(0)
        lowered = HeightOffsetSampler(offset_m=(0.02, 0.02)).lower(frame, edges, 0, 1, rng)
        pushed = DepthOffsetSampler(offset_m=(0.04, 0.04)).lower(frame, edges, 0, 1, rng)
        com, mass = truth(heap)
        verdicts = judge(heap, np.array([[g.x, g.y, g.z, g.theta]
                                                for g in (lowered, pushed)]), com, mass)
    assert lowered.z == pytest.approx(0.02, abs=1e-6)
    # 40 mm along a ray 35 deg from vertical: 23 mm away from the camera, 33 mm down.
    assert pushed.x - lowered.x == pytest.approx(0.023, abs=0.003)
    assert [REASONS[r] for r in verdicts.reason] == ["ok", "collision"]


def test_true_labels_tell_a_good_grasp_from_a_miss_a_collision_and_two_objects():
    # Two 40 mm boxes, their centres 70 mm apart along y.
    placements = [(0.0, 0.0, 0.0), (0.0, 0.07, 0.0)]
    with Heap([SMALL_BOX, SMALL_BOX], np.random.default_rng(0), settle_s=0.2,
              placements=placements) as heap:
        com, mass = truth(heap)
        grasps = np.array([
            [0.0, -0.005, 0.02, 0.0],     # across the first box: holds
            [0.3, 0.3, 0.02, 0.0],        # on the bare floor: closes on nothing
            [0.0, 0.0, 0.02, np.pi / 2],  # jaws along y: a finger lands on the second box
            [0.0, -0.03, 0.02, 0.0],      # only the pads' edges reach the first box
        ])
        verdicts = [REASONS[r] for r in judge(heap, grasps, com, mass).reason]
        assert verdicts == ["ok", "miss", "collision", "off_pad"]
        # Centred between the boxes, open 125 mm: each jaw meets a different box.
        pinch = judge(heap, np.array([[0.0, 0.035, 0.015, np.pi / 2]]), com, mass,
                      opening=0.125).reason
        assert REASONS[pinch[0]] == "two_objects"


def test_crop_is_centred_on_the_grasp_and_turned_to_its_axis():
    k = XTION
    depth = np.full((k.height, k.width), 1.0, np.float32)
    u0, v0, angle = 300.0, 220.0, np.deg2rad(30.0)
    v, u = np.mgrid[0 : k.height, 0 : k.width]
    # A 6-pixel bar through (u0, v0) along ``angle``, 5 cm nearer the camera.
    across = -(u - u0) * np.sin(angle) + (v - v0) * np.cos(angle)
    depth[np.abs(across) < 3] = 0.95
    crop = crops(depth, np.array([[u0, v0, angle, 0.95]]))[0]
    assert crop.shape == (CROP_PX, CROP_PX)
    middle = CROP_PX // 2
    # The bar runs along the crop's middle rows, the jaw axis; elsewhere is the far plane.
    assert np.allclose(crop[middle - 1 : middle + 1, 2:-2], 0.0, atol=1e-3)
    assert np.all(crop[:middle - 3] > 0.04) and np.all(crop[middle + 3:] > 0.04)
    # Turned another way, the bar crosses the crop instead.
    crossed = crops(depth, np.array([[u0, v0, angle + np.pi / 2, 0.95]]))[0]
    assert np.allclose(crossed[2:-2, middle - 1 : middle + 1], 0.0, atol=1e-3)


def test_image_grasp_puts_the_grasp_where_the_camera_sees_it(long_box):
    frame = frame_of(long_box, tilted_camera(12.0))
    grasps = HeightOffsetSampler().sample(frame, 10, np.random.default_rng(3))
    image = image_grasps(frame, grasps)
    back = frame.world_points(image[:, :2], image[:, 3])
    assert np.allclose(back, [g.position for g in grasps], atol=1e-6)


def test_jaws_open_as_far_as_the_object_needs_about_the_grasp():
    from executive.skills.control import GraspPose
    from executive.skills.grasping.dexnet import MIN_OPENING_M, opening_about

    # The top of a 60 x 40 mm box, as a detection's points.
    xs, ys = np.meshgrid(np.linspace(-0.03, 0.03, 31), np.linspace(-0.02, 0.02, 21))
    points = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.03)])
    across_short = opening_about(GraspPose(0.0, 0.0, 0.02, np.pi / 2), points)
    assert across_short == pytest.approx(0.04 + 0.03)
    shifted = opening_about(GraspPose(0.01, 0.0, 0.02, 0.0), points)
    assert shifted == pytest.approx(2 * 0.04 + 0.03)  # the far end is 40 mm from the grasp
    assert opening_about(GraspPose(0.0, 0.0, 0.02, 0.0), points[:1]) >= MIN_OPENING_M


def test_a_sheet_too_flat_for_depth_edges_gets_its_pairs_from_its_outline():
    with Heap([SHEET], np.random.default_rng(0), settle_s=0.2, placements=[(0, 0, 0)]) as heap:
        T = tilted_camera(12.0)
        depth, on_object = heap.view(T, NOMINAL)
    frame = DepthFrame(depth, XTION, T)
    sampler = HeightOffsetSampler()
    assert sampler.sample(frame, 50, np.random.default_rng(0)) == []
    edges = outline_edges(frame, on_object)
    centre = edges.pixels.mean(axis=0)
    assert np.all(np.einsum("ij,ij->i", edges.pixels - centre, edges.normals) > 0)  # outwards
    grasps = sampler.sample(frame, 50, np.random.default_rng(0), outline=on_object)
    assert len(grasps) >= 20
    # Across the 70 mm side or the 100 mm one, never corner to corner.
    angle = np.abs((np.array([g.theta for g in grasps]) + np.pi / 2) % np.pi - np.pi / 2)
    assert np.all((angle < np.deg2rad(30)) | (angle > np.deg2rad(60)))


def test_a_grasp_planned_low_is_judged_with_its_tips_on_the_floor():
    # An 8 mm rod: a grasp point 14 mm up leaves the open tips 9 mm up, above the rod's
    # top; the robot takes any grasp planned below 20 mm from the floor.
    rod = make_spec("test_rod", "rod", (box(0.08, 0.004, 0.004),), 0.03, 0.4, (0.2, 0.6, 0.6),
                    cls="scrap")
    with Heap([rod], np.random.default_rng(0), settle_s=0.2, placements=[(0, 0, 0)]) as heap:
        com, mass = truth(heap)
        across = np.array([[0.0, 0.0, 0.014, np.pi / 2]])
        as_planned = judge(heap, across, com, mass, opening=0.06)
        from_floor = judge(heap, across, com, mass, opening=0.06, floor_grasp_tcp_m=0.02)
    assert REASONS[as_planned.reason[0]] == "miss"
    assert REASONS[from_floor.reason[0]] == "ok"


def test_the_height_offset_keeps_a_refit_grasp_below_the_local_top():
    with Heap([SHEET, LONG_BOX], np.random.default_rng(0), settle_s=0.2,
              placements=[(0.0, 0.0, 0.0), (0.0, 0.2, 0.0)]) as heap:
        frame = frame_of(heap, look_at(np.array([-0.2, 0.1, 0.9]), np.array([0.0, 0.1, 0.0])))
    sampler = HeightOffsetSampler()
    # Refits that drifted up: 25 mm over the 3 mm sheet, 70 mm over the 60 mm box.
    drifted = [GraspPose(0.0, 0.0, 0.025, 0.0), GraspPose(0.0, 0.2, 0.07, 0.0),
               GraspPose(0.0, 0.2, 0.02, 0.0)]
    sheet, box_high, box_low = sampler.constrain(frame, drifted)
    assert sheet.z == pytest.approx(MIN_TCP_HEIGHT_M)
    assert box_high.z == pytest.approx(0.06 - 0.015, abs=0.003)
    assert box_low.z == pytest.approx(0.02)
    assert DepthOffsetSampler().constrain(frame, drifted) == drifted
