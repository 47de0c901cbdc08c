"""The declutter stages as skills: perceive, choose, plan, align, grasp, verify, transport,
drop and return. Each works through a RobotInterface and raises SkillFailure with what the
robot observed when it cannot do its job."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..robot.contract import RobotInterface
from ..robot.errors import MotionTimeout
from ..robot.hsr import FINGER_LENGTH_M, MAX_THROW_M, TCP_FROM_PALM_M
from ..robot.observation import Observation
from ..robot.site import workspace_bounds
from . import control
from .classify import AppearanceClassifier
from .control import GraspPose
from .failures import SkillFailure
from .grasping import GraspCandidate, GraspPlanner, NoGrasp
from .perception import Detection, missing_fraction, nearest, segment

SURVEY_TILT_DEG = 34.0
"""Optical axis from vertical for the survey view from home: the whole workspace in view."""
EMPTY_JAWS_M = 0.003
"""A closed gripper narrower than this holds nothing."""
LOST_GRIP_M = 0.010
"""Jaws that close this far past their grip have nothing left between them."""
STUCK_OPEN_M = 0.015
"""Jaws that stop closer than this to their opening met the object's top, not its sides
(the opening is the perceived span plus 30 mm)."""
FLOOR_GRASP_TCP_M = 0.013
"""Grasps planned this low (tips within 8 mm of the floor, inside the arm lift's error) are
taken from the floor: the tips go down until the wrist sensor feels the floor and stay on it as
the jaws close, whatever the lift's error and however the tips move as the fingers close
(Dex-Net MM Sect. V-B: height error is the main failure). Higher grasps descend as planned:
gripping a taller object at its very bottom edge (a lidded box) can hook it on a finger."""
FLOOR_GRASP_MAX_HEIGHT_M = 0.022
"""Objects seen this tall or taller keep their planned height, however low: taken from the floor,
the pads would meet a foot or flange at the bottom (a knob's skirt) instead of the body."""
TIPS_BELOW_TCP_M = FINGER_LENGTH_M - TCP_FROM_PALM_M
FLOOR_PROBE_M = 0.015
"""A floor grasp's guarded descent aims this far below the floor, so it surely meets it."""
TOUCH_FORCE_N = 8.0
"""A push on the hand that stops a guarded descent: well above the sensor's ~0.3 N of
acceleration while the arm moves, well below what tips an object over."""
FLOOR_BAND_M = 0.012
"""Tips that touch down this far above the floor (by the encoders) are on the object:
the lift's own error stays within about 7 mm."""
LIFT_CHECK_M = 0.30
HOLD_CHECK_S = 5.0
RELOCATE_TOLERANCE_M = 0.06
DEPTH_HOLE_FRACTION = 0.2
HOME = np.zeros(3)
SKIPPED_RADIUS_M = 0.1
"""Detections this close to an object given up on are that object (perhaps nudged)."""
BIN_LANE_M = 0.6
DROP_HEIGHT_M = 0.26
"""Grasp-point height when the jaws open over a bin (rims stand 0.18 m high)."""
"""The base drives to this far in front of a bin's centre before stepping up to it."""


@dataclass(frozen=True)
class Scene:
    """What a survey found: labelled detections and the frame they came from."""

    detections: tuple[Detection, ...]
    observation: Observation


def survey_posture(tilt_deg: float = SURVEY_TILT_DEG) -> dict[str, float]:
    """Return the arm-up, head-down posture for a view ``tilt_deg`` from vertical."""
    return {**control.LOOK, "head_tilt": -np.deg2rad(90.0 - tilt_deg)}


def look(robot: RobotInterface, classifier: AppearanceClassifier, rng: np.random.Generator,
         ignore: Sequence[np.ndarray] = (), tilt_deg: float = SURVEY_TILT_DEG) -> Scene:
    """Capture a frame and return the labelled objects in it, less those near ``ignore``.

    Raises SkillFailure camera.depth_hole when the frame is missing depth in its centre, and
    perceive.empty when no object is seen.
    """
    robot.move_joints(survey_posture(tilt_deg))
    obs = robot.capture()
    hole = missing_fraction(obs)
    if hole > DEPTH_HOLE_FRACTION:
        raise SkillFailure("camera.depth_hole",
                           f"{hole:.0%} of the central image has no depth")
    found = segment(obs, workspace_bounds(), robot.base_pose()[:2], rng)
    found = [d for d in found
             if all(np.hypot(*(d.centroid[:2] - p[:2])) > SKIPPED_RADIUS_M for p in ignore)]
    if not found:
        raise SkillFailure("perceive.empty", "no object stands on the workspace floor")
    return Scene(tuple(classifier.label(d, obs.rgb) for d in found), obs)


def choose_nearest(scene: Scene, robot: RobotInterface) -> Detection:
    """Return the detection nearest the robot's base."""
    choice = nearest(list(scene.detections), robot.base_pose()[:2])
    assert choice is not None  # look() never returns an empty scene
    return choice


def plan_all(planner: GraspPlanner, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
    """Return the planner's grasps, best first. Raises SkillFailure plan.no_grasp when it
    has none."""
    try:
        return planner.plan(detection, obs, exclude)
    except NoGrasp as err:
        raise SkillFailure("plan.no_grasp", str(err)) from None


def plan(planner: GraspPlanner, detection: Detection, obs: Observation,
         exclude: Sequence[GraspPose] = ()) -> GraspCandidate:
    """Return the planner's best grasp. Raises SkillFailure plan.no_grasp when it has none."""
    return plan_all(planner, detection, obs, exclude)[0]


def align(robot: RobotInterface, candidate: GraspCandidate, detection: Detection,
          planner: GraspPlanner, classifier: AppearanceClassifier, rng: np.random.Generator,
          exclude: Sequence[GraspPose] = (), check_class: bool = True
          ) -> tuple[GraspCandidate, Detection]:
    """Stand the graspable cylinder over the grasp, look again from close and refine it.

    Returns the refined grasp and the close-up detection. Raises SkillFailure
    control.base_error when the object is not near where it should be after the move,
    perceive.misclassify when the close view disagrees with the first class (if
    ``check_class``), and
    control.ik_fail when the grasp height is outside the arm lift's range.
    """
    robot.move_joints(control.LOOK)
    control.align_cylinder(robot, candidate.pose.position[:2])
    scene = look(robot, classifier, rng, tilt_deg=14.0)
    close = nearest(list(scene.detections), candidate.pose.position[:2])
    offset = float(np.hypot(*(close.centroid[:2] - detection.centroid[:2])))
    if offset > RELOCATE_TOLERANCE_M:
        raise SkillFailure("control.base_error", f"after the base move the object is "
                           f"{offset * 1e3:.0f} mm from where it was seen")
    if check_class and close.label != detection.label:
        raise SkillFailure("perceive.misclassify", f"close view says {close.label} "
                           f"({close.confidence:.0%}), first view said {detection.label}")
    refined = plan(planner, close, scene.observation, exclude)
    lift = control.cylinder_lift(robot, refined.pose.z)
    if not 0.0 <= lift <= 0.69:
        raise SkillFailure("control.ik_fail", f"grasp height {refined.pose.z * 1e3:.0f} mm "
                           f"needs arm lift {lift:.3f} m, outside [0, 0.69]")
    control.align_cylinder(robot, refined.pose.position[:2])
    return refined, close


def grasp(robot: RobotInterface, candidate: GraspCandidate,
          object_height_m: float | None = None) -> float:
    """Open, descend in the cylinder posture, close; return the measured jaw width. A grasp
    planned below FLOOR_GRASP_TCP_M is taken from the floor (``_grasp_from_floor``) unless the
    object was seen FLOOR_GRASP_MAX_HEIGHT_M tall or taller (``object_height_m``).

    Raises SkillFailure grasp.collision when the hand is blocked on the way down and grasp.miss
    when the jaws close on nothing.
    """
    pose = candidate.pose
    robot.command_gripper(candidate.width_m)
    roll = control.jaw_roll(pose.theta, robot.base_pose()[2])
    above = {**control.CYLINDER_POSTURE, "wrist_roll": roll,
             "arm_lift": control.cylinder_lift(robot, pose.z + 0.1)}
    robot.move_joints(above)
    low_object = object_height_m is None or object_height_m < FLOOR_GRASP_MAX_HEIGHT_M
    if pose.z < FLOOR_GRASP_TCP_M and low_object:
        return _grasp_from_floor(robot, candidate, above)
    _descend(robot, above, control.cylinder_lift(robot, pose.z))
    return _close_on_object(robot, candidate)


def _descend(robot: RobotInterface, above: dict[str, float], arm_lift: float,
             stop_force_n: float | None = None) -> None:
    """Lower the hand from ``above`` to ``arm_lift``, guarded by ``stop_force_n`` if given.
    Raises SkillFailure grasp.collision, back above, when the hand is blocked on its way."""
    try:
        robot.move_joints({**above, "arm_lift": arm_lift}, timeout_s=8.0,
                          stop_force_n=stop_force_n)
    except MotionTimeout:
        robot.move_joints(above)
        raise SkillFailure("grasp.collision", "the hand was blocked on its way down") from None


def _grasp_from_floor(robot: RobotInterface, candidate: GraspCandidate,
                      above: dict[str, float]) -> float:
    """Descend until the tips touch the floor, then close keeping them on it; return the
    jaw width. Raises SkillFailure grasp.collision when the tips touch down on the object,
    grasp.miss when the jaws close on nothing."""
    floor_lift = control.cylinder_lift(robot, TIPS_BELOW_TCP_M)
    _descend(robot, above, floor_lift - FLOOR_PROBE_M, TOUCH_FORCE_N)
    touched_at = robot.joints()["arm_lift"] - floor_lift
    if touched_at > FLOOR_BAND_M:
        robot.move_joints(above)
        raise SkillFailure("grasp.collision", f"the tips touched down {touched_at * 1e3:.0f} mm "
                           "above the floor: they are on the object")
    return _close_on_object(robot, candidate, follow_surface=True)


def _close_on_object(robot: RobotInterface, candidate: GraspCandidate,
                     follow_surface: bool = False) -> float:
    """Close the jaws (the tips kept on the floor with ``follow_surface``); return the width.
    Raises SkillFailure grasp.miss when they close on nothing, grasp.collision when they
    cannot close at all (the hand sits on the object)."""
    width = robot.command_gripper(0.0, follow_surface=follow_surface)
    if width < EMPTY_JAWS_M:
        control.lift(robot, 0.1)
        raise SkillFailure("grasp.miss", f"gripper closed to {width * 1e3:.1f} mm: "
                           "nothing between the jaws")
    if width > candidate.width_m - STUCK_OPEN_M:
        control.lift(robot, 0.1)
        raise SkillFailure("grasp.collision", f"jaws stayed open at {width * 1e3:.0f} mm: the "
                           "fingers are on top of the object")
    return width


def lost_hold(width_m: float, held_width_m: float) -> bool:
    """Return True when the jaws have closed past the width they gripped at: the object is
    gone (the jaws hold a target just inside the contact width)."""
    return width_m < held_width_m - LOST_GRIP_M or width_m < EMPTY_JAWS_M


def verify_lift(robot: RobotInterface, held_width_m: float) -> float:
    """Lift 30 cm and hold 5 s (the paper's success test); return the jaw width after.

    Raises SkillFailure grasp.slip when the jaws have closed past their grip: the object
    slipped out during the lift or the hold.
    """
    control.lift(robot, LIFT_CHECK_M)
    robot.wait(HOLD_CHECK_S)
    width = robot.gripper_width()
    if lost_hold(width, held_width_m):
        raise SkillFailure("grasp.slip", f"jaws closed from {held_width_m * 1e3:.0f} to "
                           f"{width * 1e3:.0f} mm during the {HOLD_CHECK_S:.0f} s hold: the "
                           "object slipped out")
    return width


def transport(robot: RobotInterface, bin_xy: np.ndarray, held_width_m: float) -> float:
    """Carry the held object over ``bin_xy``; return the jaw width on arrival.

    The base drives along the lane in front of the bins, then up to the bin facing it, so it
    never cuts a corner through a neighbouring bin. Raises SkillFailure transport.drop when the
    jaws have closed on nothing on the way.
    """
    # Carry in the cylinder posture, whatever posture a whole-body grasp left the arm in, so
    # that aligning the cylinder over the bin puts the object over it.
    q = robot.joints()
    carry = {"arm_lift": control.CARRY_LIFT_M}
    if any(abs(q[j] - v) > 1e-3 for j, v in control.CYLINDER_POSTURE.items()):
        carry.update(control.CYLINDER_POSTURE, wrist_roll=q["wrist_roll"])
    robot.move_joints(carry)
    lane = np.array([bin_xy[0] + BIN_LANE_M, bin_xy[1], np.pi])
    width = robot.gripper_width()
    for leg in (lambda: control.go_to(robot, lane),
                lambda: control.align_cylinder(robot, bin_xy)):
        leg()
        width = robot.gripper_width()
        if lost_hold(width, held_width_m):
            raise SkillFailure("transport.drop", f"jaws closed from {held_width_m * 1e3:.0f} "
                               f"to {width * 1e3:.0f} mm on the way to the bin: the object fell")
    return width


def drop(robot: RobotInterface) -> float:
    """Lower the held object to just above the bin's rim, open the jaws and let it fall;
    return the jaw width reached.

    A jaw that did not open (the object wedged between the pads) is opened again after a
    small lift, up to three times.
    """
    robot.move_joints({"arm_lift": control.cylinder_lift(robot, DROP_HEIGHT_M)})
    width = robot.command_gripper(MAX_THROW_M)
    for _ in range(3):
        if width > MAX_THROW_M - 0.01:
            break
        control.lift(robot, 0.02)
        robot.command_gripper(width - 0.01)
        width = robot.command_gripper(MAX_THROW_M)
    robot.wait(1.0)
    robot.move_joints({"arm_lift": control.CARRY_LIFT_M})
    return width


def return_home(robot: RobotInterface) -> None:
    """Back away from whatever is in front, drive to the survey pose and correct the base
    estimate there."""
    back_off(robot, 0.2)
    control.go_to(robot, HOME)
    robot.localise()


def back_off(robot: RobotInterface, distance_m: float = 0.15) -> None:
    """Raise the arm and move the base straight back by ``distance_m``."""
    robot.move_joints(control.LOOK)
    robot.move_base((-distance_m, 0.0, 0.0))


def bin_for(label: str, bins: dict[str, tuple[float, float]]) -> np.ndarray:
    """Return the centre of the bin for class ``label``."""
    return np.asarray(bins[label], dtype=float)


def grasp_whole_body(robot: RobotInterface, candidate: GraspCandidate, controller: str) -> float:
    """Grasp with a whole-body IK controller (``ik`` or ``ik_tuned``): reach above the grasp,
    descend, close; return the measured jaw width.

    Raises SkillFailure grasp.collision when the hand is blocked, grasp.miss when the jaws
    close on nothing.
    """
    pose = candidate.pose
    robot.command_gripper(candidate.width_m)
    above = GraspPose(pose.x, pose.y, pose.z + 0.1, pose.theta)
    control.reach(robot, controller, above)
    try:
        control.reach(robot, controller, pose)
    except MotionTimeout:
        raise SkillFailure("grasp.collision", "the hand was blocked on its way down") from None
    return _close_on_object(robot, candidate)


def release_and_retreat(robot: RobotInterface, back_off_m: float = 0.0) -> None:
    """Open the jaws, raise the arm, back away by ``back_off_m`` and drive home: the safe
    start for another attempt after a failure."""
    robot.command_gripper(0.135)
    robot.move_joints(control.LOOK)
    if back_off_m > 0:
        robot.move_base((-back_off_m, 0.0, 0.0))
    control.go_to(robot, HOME)
    robot.localise()
