"""The operator's grasp labels (JSON Lines, schema ``executive.grasp_labels/1``) and the frames
they were given on (``.npz``).

A label file holds one JSON object a line, each one judgement of one proposed grasp::

    {"schema": "executive.grasp_labels/1", "frame": "seed3.npz", "object": 0,
     "grasp": {"u": 321.4, "v": 198.0, "angle": -2.53, "width_px": 74.8, "depth": 0.975},
     "label": "good", "score": 0.8, "correction": {"du": 4.0, "dv": -2.0, "dtheta": 0.1},
     "operator": "ana", "time": "2025-05-01T10:02:11+00:00"}

- ``frame``: the frame's ``.npz`` (``write_frame``), relative to the label file;
- ``object``: the object's instance index in the frame (a whole number, 0 or more) or its id;
- ``grasp``: the grasp as proposed, in the image: centre pixel ``u``, ``v``; ``angle`` (rad) of
  the jaw axis in the image (atan2 of its image direction, v pointing down); ``width_px``, the
  span of the jaws (and of the grasp's crop) in pixels; ``depth`` (m) of the grasp point along
  the optical axis;
- at least one of ``label`` ("good" or "bad"), ``score`` (0 to 1, higher is better) and
  ``correction`` (``du``, ``dv`` in pixels and ``dtheta`` in rad: the grasp the operator would
  rather have is the proposed one moved by these);
- ``operator``: who gave it; ``time``: when, ISO-8601 (with its offset from UTC).

No other field is allowed: a misspelt one is reported rather than ignored. Blank lines are
skipped. A frame ``.npz`` holds ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres (holes
as 0 or NaN), ``intrinsics`` (fx, fy, cx, cy), ``candidates`` (K, 5): u, v, angle, width_px,
depth of each proposed grasp, best first, ``quality`` (K,), and optionally ``camera_pose``
(4 x 4, T_world_camera) and ``objects`` (K,): each candidate's object instance index.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA = "executive.grasp_labels/1"
"""The ``schema`` every line of a label file carries."""
VERDICTS = ("good", "bad")
"""The values ``label`` may take."""
FIELDS = ("schema", "frame", "object", "grasp", "label", "score", "correction", "operator",
          "time")
GRASP_FIELDS = ("u", "v", "angle", "width_px", "depth")
CORRECTION_FIELDS = ("du", "dv", "dtheta")


class LabelFileError(ValueError):
    """A label file, or one label, cannot be used; ``problems`` lists every reason, each naming
    the file, the line and the field."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("\n".join(problems))


class FrameFileError(ValueError):
    """A frame ``.npz`` cannot be used; ``problems`` lists every reason, each naming the file
    and the array."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("\n".join(problems))


@dataclass(frozen=True)
class ImageGrasp:
    """A grasp as the image shows it: centre pixel, jaw-axis angle (rad), jaw span (px) and
    the grasp point's depth (m)."""

    u: float
    v: float
    angle: float
    width_px: float
    depth: float


@dataclass(frozen=True)
class Correction:
    """How the operator would move a proposed grasp: ``du``, ``dv`` (px), ``dtheta`` (rad)."""

    du: float
    dv: float
    dtheta: float


@dataclass(frozen=True)
class GraspLabel:
    """One line of a label file. Construction checks the fields and raises LabelFileError
    naming every bad one (without a file or line: the label is not in a file yet)."""

    frame: str
    object: int | str
    grasp: ImageGrasp
    operator: str
    time: str
    label: str | None = None
    score: float | None = None
    correction: Correction | None = None

    def __post_init__(self) -> None:
        problems = label_problems(self.as_dict())
        if problems:
            raise LabelFileError(problems)

    def as_dict(self) -> dict[str, Any]:
        """Return the line as a JSON-ready dict: the fields not given are left out."""
        record: dict[str, Any] = {"schema": SCHEMA, "frame": self.frame,
                                  "object": _plain(self.object),
                                  "grasp": _fields(self.grasp, GRASP_FIELDS)}
        if self.label is not None:
            record["label"] = self.label
        if self.score is not None:
            record["score"] = _plain(self.score)
        if self.correction is not None:
            record["correction"] = _fields(self.correction, CORRECTION_FIELDS)
        record["operator"] = self.operator
        record["time"] = self.time
        return record

    def frame_path(self, label_file: Path) -> Path:
        """Return where the frame is, given the label file this label belongs to."""
        return Path(label_file).parent / self.frame

    @classmethod
    def from_dict(cls, record: dict[str, Any]) -> GraspLabel:
        """Return the label a line's dict describes. Raises LabelFileError naming every bad
        field (as ``label_problems`` does)."""
        problems = label_problems(record)
        if problems:
            raise LabelFileError(problems)
        correction = record.get("correction")
        score = record.get("score")
        return cls(frame=record["frame"], object=record["object"],
                   grasp=ImageGrasp(*(float(record["grasp"][k]) for k in GRASP_FIELDS)),
                   operator=record["operator"], time=record["time"], label=record.get("label"),
                   score=None if score is None else float(score),
                   correction=None if correction is None else
                   Correction(*(float(correction[k]) for k in CORRECTION_FIELDS)))


def _fields(value: Any, names: Sequence[str]) -> dict[str, Any]:
    return {name: _plain(getattr(value, name)) for name in names}


def _plain(value: Any) -> Any:
    """Return numpy's numbers as Python's (JSON writes only those); anything else as it is."""
    if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        return float(value)
    return value


def now() -> str:
    """Return the present time as ISO-8601 in UTC, to the second: a label's ``time``."""
    return datetime.now(timezone.utc).replace(microsecond=0).isoformat()


def _number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) \
        and math.isfinite(value)


def _check_numbers(value: Any, where: str, names: Sequence[str], problems: list[str],
                   positive: Sequence[str] = ()) -> None:
    if not isinstance(value, dict):
        problems.append(f"{where}: expected an object with {', '.join(names)}, got "
                        f"{json.dumps(value)}")
        return
    for name in names:
        if name not in value:
            problems.append(f"{where}.{name}: missing")
        elif not _number(value[name]):
            problems.append(f"{where}.{name}: {json.dumps(value[name])} is not a finite number")
        elif name in positive and value[name] <= 0:
            problems.append(f"{where}.{name}: {value[name]} must be more than 0")
    for name in value:
        if name not in names:
            problems.append(f"{where}.{name}: unknown field (expected {', '.join(names)})")


def label_problems(record: Any) -> list[str]:
    """Return what is wrong with one line's value (empty when it is a good label), each
    problem starting with the field's name, e.g. ``score: 1.4 is outside [0, 1]``."""
    if not isinstance(record, dict):
        return [f"expected a JSON object, got {json.dumps(record)[:60]}"]
    problems: list[str] = []
    for name in record:
        if name not in FIELDS:
            problems.append(f"{name}: unknown field (expected {', '.join(FIELDS)})")
    for name in ("schema", "frame", "object", "grasp", "operator", "time"):
        if name not in record:
            problems.append(f"{name}: missing")
    if "schema" in record and record["schema"] != SCHEMA:
        problems.append(f"schema: {json.dumps(record['schema'])} is not '{SCHEMA}'")
    frame = record.get("frame")
    if "frame" in record:
        if not isinstance(frame, str) or not frame.strip():
            problems.append(f"frame: expected the frame file's path, got {json.dumps(frame)}")
        elif Path(frame).is_absolute():
            problems.append(f"frame: '{frame}' is absolute: give it relative to the label file")
    instance = record.get("object")
    if "object" in record and not (
            (isinstance(instance, int) and not isinstance(instance, bool) and instance >= 0)
            or (isinstance(instance, str) and instance.strip())):
        problems.append(f"object: {json.dumps(instance)} is neither an instance index (a whole "
                        "number, 0 or more) nor an object id")
    if "grasp" in record:
        _check_numbers(record["grasp"], "grasp", GRASP_FIELDS, problems,
                       positive=("width_px", "depth"))
    _check_judgement(record, problems)
    operator = record.get("operator")
    if "operator" in record and (not isinstance(operator, str) or not operator.strip()):
        problems.append(f"operator: expected a name, got {json.dumps(operator)}")
    if "time" in record and not _is_time(record["time"]):
        problems.append(f"time: {json.dumps(record['time'])} is no ISO-8601 time "
                        "(e.g. 2025-05-01T10:02:11+00:00)")
    return problems


def _check_judgement(record: dict[str, Any], problems: list[str]) -> None:
    if not any(record.get(k) is not None for k in ("label", "score", "correction")):
        problems.append("label, score, correction: none given: a line needs at least one")
    verdict = record.get("label")
    if verdict is not None and verdict not in VERDICTS:
        problems.append(f"label: {json.dumps(verdict)} is not 'good' or 'bad'")
    score = record.get("score")
    if score is not None:
        if not _number(score):
            problems.append(f"score: {json.dumps(score)} is not a finite number")
        elif not 0.0 <= score <= 1.0:
            problems.append(f"score: {score} is outside [0, 1]")
    if record.get("correction") is not None:
        _check_numbers(record["correction"], "correction", CORRECTION_FIELDS, problems)


def _is_time(value: Any) -> bool:
    if not isinstance(value, str):
        return False
    text = value[:-1] + "+00:00" if value.endswith(("Z", "z")) else value
    try:
        datetime.fromisoformat(text)
    except ValueError:
        return False
    return True


def read_labels(path: Path) -> list[GraspLabel]:
    """Return every label in the label file ``path``, in file order (an empty file has none).

    Raises LabelFileError listing every problem at once, each as ``FILE:LINE: field: what``:
    lines that are no JSON, fields missing, unknown or out of range; or that the file cannot be
    read at all.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise LabelFileError([f"{path}: cannot read the label file ({err.strerror or err})"]) \
            from None
    labels: list[GraspLabel] = []
    problems: list[str] = []
    for number, raw in enumerate(data.split(b"\n"), start=1):
        if not raw.strip():
            continue
        try:
            record = json.loads(raw.decode("utf-8"))
        except UnicodeDecodeError:
            problems.append(f"{path}:{number}: the line is not UTF-8 text")
            continue
        except json.JSONDecodeError as err:
            problems.append(f"{path}:{number}: not a JSON object ({err.msg} at column "
                            f"{err.colno})")
            continue
        found = label_problems(record)
        if found:
            problems.extend(f"{path}:{number}: {p}" for p in found)
        else:
            labels.append(GraspLabel.from_dict(record))
    if problems:
        raise LabelFileError(problems)
    return labels


def append_label(path: Path, label: GraspLabel) -> None:
    """Append ``label`` to the label file ``path`` as one line, creating the file (and its
    folder) when absent. The line goes in one write to a file opened for appending and is
    flushed to the disk before this returns, so nothing recorded before is lost; a line cut
    short by an earlier crash is ended first, so that it stays one bad line. Raises OSError
    when the file cannot be written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    line = json.dumps(label.as_dict(), separators=(", ", ": ")) + "\n"
    with open(path, "ab") as out:
        if out.tell() > 0:
            with open(path, "rb") as earlier:
                earlier.seek(-1, os.SEEK_END)
                if earlier.read(1) != b"\n":
                    line = "\n" + line
        out.write(line.encode("utf-8"))  # one write of the whole line, buffered until flush
        out.flush()
        os.fsync(out.fileno())


@dataclass(frozen=True)
class LabelFrame:
    """A frame as labels are given on: the images, the camera and the proposed grasps."""

    rgb: np.ndarray
    """(H, W, 3) uint8."""
    depth: np.ndarray
    """(H, W) float32 metres; holes as 0 or NaN."""
    intrinsics: tuple[float, float, float, float]
    """fx, fy, cx, cy in pixels."""
    candidates: np.ndarray
    """(K, 5) float: u, v, angle, width_px, depth of each proposed grasp, best first."""
    quality: np.ndarray
    """(K,) the planner's quality of each candidate."""
    camera_pose: np.ndarray | None = None
    """T_world_camera, 4 x 4, when known."""
    objects: np.ndarray | None = None
    """(K,) each candidate's object instance index, when known."""

    def grasp(self, index: int) -> ImageGrasp:
        """Return candidate ``index`` (0 is the best) as an ImageGrasp."""
        return ImageGrasp(*(float(x) for x in self.candidates[index]))

    def object_of(self, index: int) -> int:
        """Return candidate ``index``'s object instance index (0 when the frame has none)."""
        return 0 if self.objects is None else int(self.objects[index])


def frame_problems(rgb: Any, depth: Any, intrinsics: Any, candidates: Any, quality: Any,
                   camera_pose: Any = None, objects: Any = None) -> list[str]:
    """Return what is wrong with a frame's arrays (empty when they make a frame), each problem
    starting with the array's name."""
    problems: list[str] = []
    rgb, depth = np.asarray(rgb), np.asarray(depth)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        problems.append(f"rgb: expected (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    if depth.ndim != 2 or depth.dtype.kind != "f":
        problems.append(f"depth: expected (H, W) float metres, got {depth.shape} {depth.dtype}")
    elif rgb.ndim == 3 and rgb.shape[:2] != depth.shape:
        problems.append(f"depth: {depth.shape} is not the size of rgb {rgb.shape[:2]}")
    elif not (np.nan_to_num(depth) > 0).any():
        problems.append("depth: no pixel has depth")
    try:
        k = np.asarray(intrinsics, dtype=np.float64)
    except (TypeError, ValueError):
        k = np.zeros(0)
    if k.shape != (4,) or not np.isfinite(k).all() or min(k[:2]) <= 0:
        problems.append(f"intrinsics: expected fx, fy, cx, cy (fx, fy > 0), got "
                        f"{np.asarray(intrinsics, dtype=object).tolist()}")
    grasps, quality = np.asarray(candidates), np.asarray(quality)
    if grasps.ndim != 2 or grasps.shape[1] != 5 or grasps.dtype.kind not in "iuf" \
            or not np.isfinite(grasps).all():
        problems.append(f"candidates: expected (K, 5) finite u, v, angle, width_px, depth, got "
                        f"{grasps.shape} {grasps.dtype}")
    elif len(grasps) == 0:
        problems.append("candidates: no grasp to label")
    elif (grasps[:, 3:] <= 0).any():
        problems.append("candidates: width_px and depth must be more than 0")
    if quality.ndim != 1 or quality.dtype.kind not in "iuf" or len(quality) != len(grasps):
        problems.append(f"quality: expected ({len(grasps)},) numbers, one a candidate, got "
                        f"{quality.shape} {quality.dtype}")
    if camera_pose is not None:
        pose = np.asarray(camera_pose)
        if pose.shape != (4, 4) or pose.dtype.kind not in "iuf" or not np.isfinite(pose).all():
            problems.append(f"camera_pose: expected a finite 4 x 4 matrix, got {pose.shape}")
    if objects is not None:
        index = np.asarray(objects)
        if index.shape != (len(grasps),) or index.dtype.kind not in "iu" or (index < 0).any():
            problems.append(f"objects: expected ({len(grasps)},) instance indices 0 or more, "
                            f"got {index.shape} {index.dtype}")
    return problems


def write_frame(path: Path, rgb: np.ndarray, depth: np.ndarray, intrinsics: Sequence[float],
                candidates: np.ndarray, quality: np.ndarray,
                camera_pose: np.ndarray | None = None, *,
                objects: np.ndarray | None = None) -> Path:
    """Write a frame to the ``.npz`` file ``path`` (replacing it whole, never half-written) and
    return ``path``. Raises FrameFileError naming every bad array (see ``frame_problems``), or
    OSError when the file cannot be written."""
    path = Path(path)
    problems = frame_problems(rgb, depth, intrinsics, candidates, quality, camera_pose, objects)
    if problems:
        raise FrameFileError([f"{path}: {p}" for p in problems])
    arrays = {"rgb": np.asarray(rgb, np.uint8), "depth": np.asarray(depth, np.float32),
              "intrinsics": np.asarray(intrinsics, np.float64),
              "candidates": np.asarray(candidates, np.float64),
              "quality": np.asarray(quality, np.float64)}
    if camera_pose is not None:
        arrays["camera_pose"] = np.asarray(camera_pose, np.float64)
    if objects is not None:
        arrays["objects"] = np.asarray(objects, np.int64)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    with open(partial, "wb") as out:
        np.savez_compressed(out, **arrays)
    os.replace(partial, path)
    return path


def read_frame(path: Path) -> LabelFrame:
    """Return the frame in the ``.npz`` file ``path`` (as ``write_frame`` writes it).

    Raises FrameFileError listing every problem, each naming the file and the array: the file
    is missing or no ``.npz`` archive, an array is missing, of the wrong shape or type.
    """
    path = Path(path)
    try:
        stored = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise FrameFileError([f"{path}: no such file"]) from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise FrameFileError([f"{path}: not a readable .npz frame archive ({err})"]) from None
    if not isinstance(stored, np.lib.npyio.NpzFile):
        raise FrameFileError([f"{path}: a single array, not an .npz frame archive"])
    try:
        with stored:
            arrays = {name: stored[name] for name in stored.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise FrameFileError([f"{path}: an array cannot be read ({err})"]) from None
    required = ("rgb", "depth", "intrinsics", "candidates", "quality")
    missing = [f"{path}: {name}: missing" for name in required if name not in arrays]
    if missing:
        raise FrameFileError(missing)
    problems = frame_problems(*(arrays[n] for n in required), arrays.get("camera_pose"),
                              arrays.get("objects"))
    if problems:
        raise FrameFileError([f"{path}: {p}" for p in problems])
    fx, fy, cx, cy = (float(x) for x in arrays["intrinsics"])
    k = (fx, fy, cx, cy)
    return LabelFrame(arrays["rgb"], arrays["depth"].astype(np.float32), k,
                      arrays["candidates"].astype(np.float64),
                      arrays["quality"].astype(np.float64), arrays.get("camera_pose"),
                      arrays.get("objects"))
