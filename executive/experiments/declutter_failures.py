"""Failure modes of the declutter benchmark: why a grasp attempt failed, why an object did not
end in the bin of its class. The benchmark is the scorer: it reads ground truth.

Everything is decided here, from one trial's stage records and the run report's ``objects``.
Each record carries its ``truth``: the true ``object`` and ``class`` it is about, as the runner
files them, plus what the benchmark notes as the record is written (``declutter.run_one``):
on ``plan`` and ``align`` records ``object_z_m`` (the object's true [bottom, top]) and
``object_xy_m`` (its true footprint, [x_min, y_min, x_max, y_max]); on ``grasp`` records
``tcp_xy_m``, where the grasp point truly stands once the stage is over (a failed grasp has only
lifted the hand straight up since the jaws closed). The rules are the data below (``MODES``,
``KIND_MODES``, ``HEIGHT_MARGIN_M``, ``LATERAL_MARGIN_M``) and the small functions after it;
``docs/declutter.md`` states them in words.

What the truth does not hold: how high the finger tips really were when the jaws closed. The
height rule therefore compares the *planned* tips (the grasp's TCP height less
``TIPS_BELOW_TCP_M``) with the object's true extent, and allows the arm lift's error as a
margin (see ``height_fault``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fnmatch import fnmatch

from ..skills.stages.grasp import TIPS_BELOW_TCP_M

MODES: dict[str, str] = {
    "height_error": "a grasp whose planned finger tips stood less than HEIGHT_MARGIN_M below "
                    "the object's true top (or above it) and closed on nothing or let it slip "
                    "(grasp.miss, grasp.slip), or tips planned more than HEIGHT_MARGIN_M below "
                    "its true bottom (grasp.miss, grasp.slip, grasp.collision); never a floor "
                    "grasp, whose guarded descent puts the tips on the floor",
    "planning": "the planner had no grasp on the object (plan.no_grasp)",
    "motion": "a control failure (control.*), a stage past its time budget (*.timeout), or "
              "jaws that closed on nothing (grasp.miss, no height error) with the true grasp "
              "point more than LATERAL_MARGIN_M outside the object's true footprint: the hand "
              "stood beside it (also a grasp.miss whose position truth is missing)",
    "ungraspable": "the hand met the object instead of straddling it (grasp.collision), the "
                   "object slipped out during the lift-and-hold (grasp.slip), or the jaws closed "
                   "on nothing (grasp.miss) with the true grasp point over the object's true "
                   "footprint: the object escaped the pads; each without a height error",
    "dropped_in_transport": "the object fell from the jaws on the way to the bin "
                            "(transport.drop)",
    "misclassified": "the object lies in the bin of another class, or the close view kept "
                     "disagreeing with the survey's class (perceive.misclassify)",
    "left_unseen": "no stage record is about the object (never chosen) and it is in no bin: "
                   "the report's fate 'left', or knocked off the workspace unseen",
    "released_outside_bin": "the release check saw it on the floor beside the bins "
                            "(drop.outside_bin), or a drop with the object in hand logged "
                            "success, yet the truth finds it in no bin",
    "skipped": "worked on and given up (or the mission ended) after failures of more than one "
               "mode, or after none that names a cause",
}
"""Every failure mode, with its rule in words. A failed grasp attempt gets ``height_error``,
``motion`` or ``ungraspable`` (``attempt_mode``; ``skipped`` when its lift check never came);
an object not in the bin of its class gets exactly one of them all (``object_mode``)."""

HEIGHT_MARGIN_M = 0.005
"""The arm lift's error the height rule allows: the hsr reality's 3 mm bias plus one sigma of
its 2 mm noise per command (``world/effects/motion.py``, ``ArmHeightError``)."""

LATERAL_MARGIN_M = 0.005
"""How far outside the object's true footprint (its axis-aligned box on the floor) the true
grasp point may stand, after a grasp.miss, before the miss is the hand's position (``motion``)
rather than the object's escape (``ungraspable``): the box's own blur and the hand's few
millimetres of joint and base error."""

KIND_MODES: tuple[tuple[str, str], ...] = (
    ("plan.no_grasp", "planning"),
    ("perceive.misclassify", "misclassified"),
    ("transport.drop", "dropped_in_transport"),
    ("drop.outside_bin", "released_outside_bin"),
    ("control.*", "motion"),
    ("*.timeout", "motion"),
    ("grasp.miss", "motion"),
    ("grasp.collision", "ungraspable"),
    ("grasp.slip", "ungraspable"),
)
"""Failure kind pattern (``fnmatch``) -> mode, first match wins, once the height rule and, for
a grasp.miss, the lateral rule have had their say (``attempt_mode``)."""

NOT_ABOUT_AN_OBJECT = ("perceive.empty", "camera.depth_hole")
"""Failures of the survey, not of an object: counted by kind, never an object's mode."""

GRASP_FAILURES = ("grasp.miss", "grasp.collision", "grasp.slip")


def kind_mode(kind: str) -> str | None:
    """Return the mode ``KIND_MODES`` gives a failure ``kind``, or None for a kind it does not
    name (a survey failure, or a kind this module does not know)."""
    return next((mode for pattern, mode in KIND_MODES if fnmatch(kind, pattern)), None)


def height_fault(kind: str, tcp_z_m: float | None, object_z_m: Sequence[float] | None,
                 floor_grasp: bool) -> str | None:
    """Return ``"above"`` or ``"below"`` when a failed grasp of ``kind`` is a height error,
    else None.

    ``tcp_z_m`` is the planned grasp point's height (the ``align`` record's ``z``, or the
    ``plan`` record's when align was skipped), ``object_z_m`` the object's true [bottom, top]
    then. The planned tips stand ``TIPS_BELOW_TCP_M`` below the grasp point. ``above``: a
    grasp.miss or grasp.slip with the tips less than HEIGHT_MARGIN_M below the top (or above
    it). ``below``: a grasp.miss, grasp.slip or grasp.collision with the tips more than
    HEIGHT_MARGIN_M below the bottom. None for a floor grasp (the tips go down to the floor on
    the wrist sensor, whatever the lift's error) and when a height is unknown.
    """
    if floor_grasp or tcp_z_m is None or object_z_m is None:
        return None
    tips = tcp_z_m - TIPS_BELOW_TCP_M
    bottom, top = object_z_m
    if kind in ("grasp.miss", "grasp.slip") and tips > top - HEIGHT_MARGIN_M:
        return "above"
    if kind in GRASP_FAILURES and tips < bottom - HEIGHT_MARGIN_M:
        return "below"
    return None


def outside_footprint(point_xy: Sequence[float] | None,
                      footprint: Sequence[float] | None) -> float | None:
    """Return how far (m) ``point_xy`` lies outside ``footprint`` ([x_min, y_min, x_max,
    y_max]), 0 inside it; None when either is unknown."""
    if point_xy is None or footprint is None:
        return None
    x, y = point_xy
    x0, y0, x1, y1 = footprint
    return float(((max(x0 - x, 0.0, x - x1)) ** 2 + (max(y0 - y, 0.0, y - y1)) ** 2) ** 0.5)


def attempt_mode(kind: str, tcp_z_m: float | None = None,
                 object_z_m: Sequence[float] | None = None,
                 floor_grasp: bool = False,
                 outside_m: float | None = None) -> tuple[str | None, str]:
    """Return (mode, why) for a failure of ``kind``: the height rule first (``height_fault``);
    then, for a grasp.miss whose true grasp point lay ``outside_m`` outside the object's true
    footprint (``outside_footprint``; None unknown), ``motion`` beyond LATERAL_MARGIN_M and
    ``ungraspable`` within it; then ``KIND_MODES``. The mode is None for a kind none names."""
    side = height_fault(kind, tcp_z_m, object_z_m, floor_grasp)
    if side is not None:
        tips = tcp_z_m - TIPS_BELOW_TCP_M
        edge = object_z_m[1] if side == "above" else object_z_m[0]
        return "height_error", (f"{kind}: planned tips {1e3 * (tips - edge):+.1f} mm from the "
                                f"object's true {'top' if side == 'above' else 'bottom'}")
    if kind == "grasp.miss" and outside_m is not None:
        if outside_m > LATERAL_MARGIN_M:
            return "motion", (f"{kind}: the grasp point stood {1e3 * outside_m:.1f} mm outside "
                              "the object's true footprint")
        return "ungraspable", f"{kind}: the jaws closed over the object's true footprint"
    mode = kind_mode(kind)
    if mode is None:
        return None, f"{kind}: no mode names it"
    return mode, kind


def _about(record: dict) -> str | None:
    return (record.get("truth") or {}).get("object")


def _kind(record: dict) -> str | None:
    return record["failure"]["kind"] if record.get("outcome") == "failure" else None


def _planned(records: Sequence[dict], at: int) -> dict:
    """Return the plan or align record (successful, not skipped) the grasp record at ``at``
    executed: the nearest before it of the same object and attempt; ``{}`` if none."""
    key = (records[at].get("object"), records[at].get("attempt"))
    for record in reversed(records[:at]):
        if record["stage"] == "grasp" or (record.get("object"), record.get("attempt")) != key:
            break
        outputs = record.get("outputs") or {}
        if (record["stage"] in ("align", "plan") and record.get("outcome") == "success"
                and "z" in outputs):
            return record
    return {}


def grasp_attempts(records: Sequence[dict]) -> list[dict]:
    """Return one dict per grasp attempt (grasp record) in a trial's stage ``records``, in
    order: ``object``, ``class`` (truth), ``attempt``, ``success`` (the jaws closed on it and it
    stayed held through the lift-and-hold check of the next verify record), ``kind`` (the grasp
    or verify failure; None on success; ``"unverified"`` when no verify record followed),
    ``mode`` and ``why`` (``attempt_mode``; "(injected)" added when the failure's kind was
    injected), ``floor_grasp``, ``planned_tips_minus_top_mm`` (the planned tips less the
    object's true top, however the grasp went down; None when unknown),
    ``outside_footprint_mm`` (how far the true grasp point stood outside the object's true
    footprint after the grasp; None when unknown) and ``faults`` (the
    faults injected into the grasp and verify records)."""
    attempts = []
    for i, record in enumerate(records):
        if record["stage"] != "grasp":
            continue
        truth = record.get("truth") or {}
        kind = _kind(record)
        faults = list(record.get("faults") or [])
        if kind is None:
            after = records[i + 1] if i + 1 < len(records) else {}
            same = (after.get("object"), after.get("attempt")) == (record.get("object"),
                                                                   record.get("attempt"))
            verified = after.get("stage") == "verify" and same
            kind = _kind(after) if verified else "unverified"
            faults += list(after.get("faults") or []) if verified else []
        planned = _planned(records, i)
        tcp_z = (planned.get("outputs") or {}).get("z")
        object_z = (planned.get("truth") or {}).get("object_z_m")
        outside = outside_footprint(truth.get("tcp_xy_m"),
                                    (planned.get("truth") or {}).get("object_xy_m"))
        floor = bool((record.get("signals") or {}).get("floor_grasp", False))
        mode, why = (None, "held") if kind is None else (
            ("skipped", "the mission ended before the lift was checked") if kind == "unverified"
            else attempt_mode(kind, tcp_z, object_z, floor, outside))
        if kind in faults:
            why += " (injected)"
        below_top = (None if tcp_z is None or object_z is None
                     else round(1e3 * (tcp_z - TIPS_BELOW_TCP_M - object_z[1]), 2))
        attempts.append({"object": truth.get("object"), "class": truth.get("class"),
                         "attempt": record.get("attempt"), "success": kind is None,
                         "kind": kind, "mode": mode, "why": why, "floor_grasp": floor,
                         "planned_tips_minus_top_mm": below_top,
                         "outside_footprint_mm": None if outside is None
                         else round(1e3 * outside, 2),
                         "faults": faults})
    return attempts


def failure_events(records: Sequence[dict], attempts: Sequence[dict] | None = None
                   ) -> list[dict]:
    """Return every failure about an object in ``records``, in order: ``object``, ``class``,
    ``stage``, ``attempt``, ``kind``, ``mode``, ``why``. Grasp and verify failures take their
    grasp attempt's mode (``attempts``, from ``grasp_attempts``, computed if not given); survey
    failures (``NOT_ABOUT_AN_OBJECT``) and records about no object are left out."""
    attempts = list(grasp_attempts(records) if attempts is None else attempts)
    by_grasp = iter(attempts)
    events, current = [], None
    for record in records:
        if record["stage"] == "grasp":
            current = next(by_grasp, None)
        kind = _kind(record)
        if kind is None or kind in NOT_ABOUT_AN_OBJECT or _about(record) is None:
            continue
        if record["stage"] in ("grasp", "verify") and current is not None \
                and current["kind"] == kind:
            mode, why = current["mode"], current["why"]
        else:
            mode, why = attempt_mode(kind)
            if kind in (record.get("faults") or []):
                why += " (injected)"
        events.append({"object": _about(record), "class": record["truth"].get("class"),
                       "stage": record["stage"], "attempt": record.get("attempt"),
                       "kind": kind, "mode": mode, "why": why})
    return events


def placed_right(obj: dict) -> bool:
    """Return True when a report object lies in the bin of its class (any bin, for an object
    without a class)."""
    return obj.get("bin") is not None and (obj.get("class") is None
                                           or obj["bin"] == obj["class"])


def object_mode(obj: dict, events: Sequence[dict], named: bool, dropped_ok: bool
                ) -> tuple[str | None, str]:
    """Return (mode, why) for one report object (``id``, ``class``, ``fate``, ``bin``): None
    when it lies in the bin of its class, else exactly one of ``MODES``, the first that holds:

    1. ``misclassified``: in the bin of another class;
    2. ``released_outside_bin``: in no bin though a drop about it logged success
       (``dropped_ok``);
    3. ``left_unseen``: in no bin and no stage record is about it (``named`` False);
    4. ``dropped_in_transport``: its last failure (of ``events``, those about it) is
       transport.drop;
    5. the one mode all its failures share;
    6. ``skipped``: failures of several modes, or none with a mode.
    """
    if placed_right(obj):
        return None, "in the bin of its class"
    if obj.get("bin") is not None:
        return "misclassified", f"a {obj['class']} in the {obj['bin']} bin"
    if dropped_ok:
        return "released_outside_bin", "a drop logged success; the truth finds it in no bin"
    if not named:
        return "left_unseen", f"never chosen; fate {obj.get('fate')}"
    if events and events[-1]["kind"] == "transport.drop":
        return "dropped_in_transport", "its last failure was transport.drop"
    modes = {e["mode"] for e in events if e["mode"] is not None}
    if len(modes) == 1:
        mode = modes.pop()
        kinds = sorted({e["kind"] for e in events if e["mode"] == mode})
        return mode, f"every failure on it was {mode} ({', '.join(kinds)})"
    if modes:
        return "skipped", f"given up after failures of {len(modes)} modes: " + \
            ", ".join(sorted(modes))
    return "skipped", "worked on; no failure on it names a cause"


def classify_trial(objects: Iterable[dict], records: Sequence[dict]) -> dict:
    """Return the failure modes of one trial: ``grasps`` (``grasp_attempts``), ``events``
    (``failure_events``) and ``objects``: each report object (``id``, ``class``, ``fate``,
    ``bin``, ``attempts``) with ``mode`` (None when placed right) and ``why``.

    ``objects`` are the run report's; ``records`` its log's stage records in order, each with
    ``truth``. Objects are matched to records by catalogue id, as the report counts attempts:
    a scene holding one id twice shares its records between the two.
    """
    grasps = grasp_attempts(records)
    events = failure_events(records, grasps)
    named = {_about(r) for r in records} - {None}
    dropped_ok = {_about(r) for r in records
                  if r["stage"] == "drop" and r.get("outcome") == "success"} - {None}
    out = []
    for obj in objects:
        mine = [e for e in events if e["object"] == obj["id"]]
        mode, why = object_mode(obj, mine, obj["id"] in named, obj["id"] in dropped_ok)
        out.append({**{k: obj.get(k) for k in ("id", "class", "fate", "bin", "attempts")},
                    "mode": mode, "why": why})
    return {"grasps": grasps, "events": events, "objects": out}
