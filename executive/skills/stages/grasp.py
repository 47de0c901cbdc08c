"""Grasp: descend on the planned grasp and close the jaws, from above or, for low grasps,
with the finger tips kept on the floor; or reach with a whole-body controller."""

from __future__ import annotations

from ...robot.contract import RobotInterface
from ...robot.errors import MotionTimeout
from ...robot.hsr import FINGER_LENGTH_M, GRIP_FORCE_N, TCP_FROM_PALM_M
from .. import control
from ..control import GraspPose
from ..failures import SkillFailure
from ..grasping import GraspCandidate
from ..signals import DISCARD, Signals

EMPTY_JAWS_M = 0.003
"""A closed gripper narrower than this holds nothing."""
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
SMALL_PART_M = 0.045
"""A part seen no larger than this across (``perception.largest_span``) is gripped gently."""
LIGHT_GRIP_FORCE_N = 10.0
"""The grip for small parts. Every catalogue part no wider than 45 mm in any direction on the
floor weighs 25 g or less, which 10 N holds many times over; the full grip spins a 3 g U clip
between the rigid pads until it falls (on 7 of 8 single-part runs at 20 N, 2 of 18 at 10 N:
docs/world.md)."""
TIPS_BELOW_TCP_M = FINGER_LENGTH_M - TCP_FROM_PALM_M
APPROACH_ABOVE_M = 0.1
"""Every grasp brings the hand this far above the grasp before it descends."""
FLOOR_PROBE_M = 0.015
"""A floor grasp's guarded descent aims this far below the floor, so it surely meets it."""
TOUCH_FORCE_N = 8.0
"""A push on the hand that stops a guarded descent: well above the sensor's ~0.3 N of
acceleration while the arm moves, well below what tips an object over."""
FLOOR_BAND_M = 0.012
"""Tips that touch down this far above the floor (by the encoders) are on the object:
the lift's own error stays within about 7 mm."""


def grip_force_for(span_m: float) -> float:
    """Return the grip force (N) for a part seen ``span_m`` across at its largest:
    LIGHT_GRIP_FORCE_N up to SMALL_PART_M, else the hand's full GRIP_FORCE_N."""
    return LIGHT_GRIP_FORCE_N if span_m <= SMALL_PART_M else GRIP_FORCE_N


def grasp(robot: RobotInterface, candidate: GraspCandidate,
          object_height_m: float | None = None, signals: Signals = DISCARD,
          grip_force_n: float = GRIP_FORCE_N) -> float:
    """Open, descend in the cylinder posture, close with ``grip_force_n``; return the measured
    jaw width. A grasp planned below FLOOR_GRASP_TCP_M is taken from the floor
    (``_grasp_from_floor``) unless the object was seen FLOOR_GRASP_MAX_HEIGHT_M tall or taller
    (``object_height_m``).

    Raises SkillFailure grasp.collision when the hand is blocked on the way down and grasp.miss
    when the jaws close on nothing. Notes ``floor_grasp``, for a floor grasp ``touch_height_mm``
    (where the wrist sensor stopped the descent, against the floor's 0), and
    ``close_width_mm`` (the jaws at close) in ``signals``.
    """
    pose = candidate.pose
    robot.command_gripper(candidate.width_m)
    roll = control.jaw_roll(pose.theta, robot.base_pose()[2])
    above = {**control.CYLINDER_POSTURE, "wrist_roll": roll,
             "arm_lift": control.cylinder_lift(robot, pose.z + APPROACH_ABOVE_M)}
    robot.move_joints(above)
    from_floor = takes_from_floor(pose, object_height_m)
    signals.note("floor_grasp", from_floor)
    if from_floor:
        floor_lift = control.cylinder_lift(robot, TIPS_BELOW_TCP_M)
        return _grasp_from_floor(robot, candidate, above, floor_lift, signals, grip_force_n)
    _descend(robot, above, control.cylinder_lift(robot, pose.z))
    return _close_on_object(robot, candidate, grip_force_n, signals=signals)


def takes_from_floor(pose: GraspPose, object_height_m: float | None) -> bool:
    """Return True when a grasp at ``pose`` is taken from the floor: planned below
    FLOOR_GRASP_TCP_M on an object seen lower than FLOOR_GRASP_MAX_HEIGHT_M (or of unknown
    height)."""
    low_object = object_height_m is None or object_height_m < FLOOR_GRASP_MAX_HEIGHT_M
    return pose.z < FLOOR_GRASP_TCP_M and low_object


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
                      above: dict[str, float], floor_lift: float, signals: Signals,
                      grip_force_n: float) -> float:
    """From the arm posture ``above``, lower the arm lift until the tips touch the floor
    (``floor_lift`` puts them on it), then close keeping them on it; return the jaw width.
    Raises SkillFailure grasp.collision when the tips touch down on the object, grasp.miss
    when the jaws close on nothing."""
    _descend(robot, above, floor_lift - FLOOR_PROBE_M, TOUCH_FORCE_N)
    touched_at = robot.joints()["arm_lift"] - floor_lift
    signals.note("touch_height_mm", 1e3 * touched_at, 2)
    if touched_at > FLOOR_BAND_M:
        robot.move_joints(above)
        raise SkillFailure("grasp.collision", f"the tips touched down {touched_at * 1e3:.0f} mm "
                           "above the floor: they are on the object")
    return _close_on_object(robot, candidate, grip_force_n, follow_surface=True,
                            signals=signals)


def _close_on_object(robot: RobotInterface, candidate: GraspCandidate, grip_force_n: float,
                     follow_surface: bool = False, signals: Signals = DISCARD) -> float:
    """Close the jaws with ``grip_force_n`` (the tips kept on the floor with
    ``follow_surface``); return the width.
    Raises SkillFailure grasp.miss when they close on nothing, grasp.collision when they
    cannot close at all (the hand sits on the object)."""
    width = robot.command_gripper(0.0, follow_surface=follow_surface, grip_force_n=grip_force_n)
    signals.note("close_width_mm", 1e3 * width, 2)
    if width < EMPTY_JAWS_M:
        control.lift(robot, 0.1)
        raise SkillFailure("grasp.miss", f"gripper closed to {width * 1e3:.1f} mm: "
                           "nothing between the jaws")
    if width > candidate.width_m - STUCK_OPEN_M:
        control.lift(robot, 0.1)
        raise SkillFailure("grasp.collision", f"jaws stayed open at {width * 1e3:.0f} mm: the "
                           "fingers are on top of the object")
    return width


def grasp_whole_body(robot: RobotInterface, candidate: GraspCandidate,
                     controller: control.Controller, object_height_m: float | None = None,
                     signals: Signals = DISCARD, grip_force_n: float = GRIP_FORCE_N) -> float:
    """Grasp with a whole-body IK controller (``ik`` or ``ik_tuned``): reach above the grasp,
    descend, close with ``grip_force_n``; return the measured jaw width. A grasp the cylinder
    controller would take from the floor (``takes_from_floor``) is taken so here too: the solve
    puts the tips on the floor, the hand goes there APPROACH_ABOVE_M higher on the arm lift,
    and the lift alone goes down until the tips touch the floor (solved above the grasp
    instead, a far reach can leave the lift too near its lower limit to come down).

    Raises SkillFailure grasp.collision when the hand is blocked or the tips touch down on the
    object, grasp.miss when the jaws close on nothing, control.ik_fail when the solve misses.
    """
    pose = candidate.pose
    robot.command_gripper(candidate.width_m)
    from_floor = takes_from_floor(pose, object_height_m)
    signals.note("floor_grasp", from_floor)
    if from_floor:
        on_floor = GraspPose(pose.x, pose.y, TIPS_BELOW_TCP_M, pose.theta)
        reached = controller.reach(robot, on_floor, raised_m=APPROACH_ABOVE_M)
        floor_lift = reached.joints["arm_lift"] - APPROACH_ABOVE_M
        return _grasp_from_floor(robot, candidate, dict(reached.joints), floor_lift, signals,
                                 grip_force_n)
    controller.reach(robot, GraspPose(pose.x, pose.y, pose.z + APPROACH_ABOVE_M, pose.theta))
    try:
        controller.reach(robot, pose)
    except MotionTimeout:
        raise SkillFailure("grasp.collision", "the hand was blocked on its way down") from None
    return _close_on_object(robot, candidate, grip_force_n, signals=signals)
