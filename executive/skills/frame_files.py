"""Reading a recorded RGB-D frame's files, in the formats cameras and published data sets use.

- depth: a ``.npy`` array in metres, (H, W) or (H, W, 1); holes as 0 or NaN;
- colour and mask: any image OpenCV reads; colour at another resolution than the depth (a
  PhoXi's colour is twice its depth's size) is registered by scaling it to the depth's size, which
  needs the same aspect ratio (the two images see the same field of view); a mask must match;
- intrinsics: ``fx,fy,cx,cy`` in pixels, or gqcnn's ``.intr`` JSON (``_fx``, ``_fy``, ``_cx``,
  ``_cy``, ``_width``, ``_height``), scaled to the depth's size as colour is;
- camera pose (``T_world_camera``): a 4 x 4 matrix in ``.json`` or ``.npy``, or gqcnn's ``.tf``
  text (autolab_core's RigidTransform: from-frame, to-frame, the translation, then the rotation
  matrix's three rows), which maps the from-frame (the camera) into the to-frame (the world).

Every reader adds what is wrong to a list of problems, each naming its file (or --intrinsics) and
the field, so that a command reports them all at once; none raises for a bad file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np

from ..configfile import shown
from ..robot.camera import Intrinsics

MAX_DEPTH_M = 10.0
"""Depths beyond this are taken for millimetres, not metres."""
SCALE_TOLERANCE = 0.01
"""Two images are registered by scaling when their sizes' ratios agree to within this share."""


class FrameError(Exception):
    """A recorded frame cannot be used; ``problems`` says why, each naming its file."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("\n".join(problems))


_KINDS = {"b": "true/false", "c": "complex", "U": "text", "S": "bytes", "M": "date",
          "m": "duration", "V": "record", "O": "Python object"}
"""What a message calls the array kinds that are no depths (all but integers and floats)."""


def read_depth(path: Path, problems: list[str]) -> np.ndarray | None:
    """Return the depth image (H x W metres, float64, every hole as 0) in the .npy file
    ``path``, or None after adding why it cannot be used to ``problems``: the file is no .npy of
    one array (empty, cut short, an .npz archive, a pickle), its values are no real numbers
    (complex, true/false, text, dates), it is not H x W or H x W x 1, no pixel has depth, some
    are infinite, or they look like millimetres. Never raises."""
    try:
        # mapped, not read: a header promising more than the file holds is refused here
        # rather than allocated, and the dtype is checked before any value is converted
        stored = np.load(path, mmap_mode="r")
    except EOFError:
        problems.append(f"{path}: the file is empty, not a .npy depth image")
        return None
    except (OSError, ValueError, TypeError) as err:
        problems.append(f"{path}: not a readable .npy depth image ({err})")
        return None
    if not isinstance(stored, np.ndarray):  # an .npz archive of named arrays
        stored.close()
        problems.append(f"{path}: an .npz archive, not a .npy depth image: save the depth "
                        "array alone with numpy.save")
        return None
    if stored.dtype.kind not in "iuf":
        problems.append(f"{path}: expected depths in metres as real numbers, got "
                        f"{_KINDS.get(stored.dtype.kind, 'other')} values ({stored.dtype})")
        return None
    shape = stored.shape
    if stored.ndim == 3 and shape[2] == 1:  # (H, W, 1), as gqcnn's and some drivers save it
        stored = stored[..., 0]
    if stored.ndim != 2:
        problems.append(f"{path}: expected a 2-D depth image (H x W or H x W x 1), got shape "
                        f"{shape}")
        return None
    try:
        with np.errstate(over="ignore"):  # a long double past float64's range: infinite
            depth_m = np.array(stored, dtype=np.float64)
    except MemoryError:
        problems.append(f"{path}: the depth image ({shape[1]} x {shape[0]}) is too large to "
                        "load")
        return None
    with np.errstate(over="ignore"):  # past float32's range: refused below as millimetres
        readable = np.isfinite(depth_m) & (depth_m.astype(np.float32) > 0)  # as planning reads
    if not readable.any():
        problems.append(f"{path}: no pixel has depth (all 0, negative, NaN or too small to "
                        "tell from 0)")
    elif np.isinf(depth_m).any():
        problems.append(f"{path}: holds infinite depths: give 0 or NaN where a pixel has no "
                        "depth")
    elif np.nanmax(depth_m) > MAX_DEPTH_M:
        problems.append(f"{path}: depths up to {np.nanmax(depth_m):.6g}: give metres, not "
                        "millimetres")
    else:
        return np.where(readable, depth_m, 0.0)  # every hole as 0, however it was written
    return None


def parse_intrinsics(text: str, width: int, height: int) -> Intrinsics:
    """Return intrinsics from "fx,fy,cx,cy" for a ``width`` x ``height`` image.

    Raises ValueError, its message starting ``--intrinsics:``, unless ``text`` is four finite
    numbers with positive focal lengths and the principal point inside the image.
    """
    try:
        fx, fy, cx, cy = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--intrinsics: expected fx,fy,cx,cy in pixels or an .intr file, got "
                         f"{shown(text)}") from None
    if not all(np.isfinite((fx, fy, cx, cy))):
        raise ValueError(f"--intrinsics: expected finite numbers, got {shown(text)}")
    if fx <= 0 or fy <= 0:
        raise ValueError(f"--intrinsics: focal lengths must be positive, got {fx}, {fy}")
    if not (0 <= cx < width and 0 <= cy < height):
        raise ValueError(f"--intrinsics: the principal point ({cx:g}, {cy:g}) lies outside the "
                         f"{width} x {height} depth image")
    return Intrinsics(width, height, fx, fy, cx, cy)


def read_intrinsics(text: str, width: int, height: int,
                    problems: list[str]) -> Intrinsics | None:
    """Return the intrinsics ``text`` gives for a ``width`` x ``height`` depth image: four
    numbers (``parse_intrinsics``) or, when it ends in ``.intr``, the gqcnn file it names
    (``read_intr``); None after adding what is wrong to ``problems``. Never raises."""
    if text.strip().lower().endswith(".intr"):
        return read_intr(Path(text.strip()), width, height, problems)
    try:
        return parse_intrinsics(text, width, height)
    except ValueError as err:
        problems.append(str(err))
        return None


INTR_FIELDS = ("_fx", "_fy", "_cx", "_cy", "_width", "_height")


def read_intr(path: Path, width: int, height: int, problems: list[str]) -> Intrinsics | None:
    """Return the intrinsics in gqcnn's ``.intr`` JSON file ``path``, scaled to a ``width`` x
    ``height`` depth image when the file's ``_width`` x ``_height`` is the same aspect at
    another size; None after adding each problem (naming the file and field) to ``problems``:
    the file is unreadable or no JSON object, a field is missing or no finite number, a focal
    length is not positive, the skew is not 0, the image size has another aspect ratio, or the
    principal point lies outside the image. Never raises."""
    try:
        blob = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        problems.append(f"--intrinsics: {path}: not a readable .intr file ({err})")
        return None
    if not isinstance(blob, dict):
        problems.append(f"{path}: expected a JSON object of intrinsics ({', '.join(INTR_FIELDS)})")
        return None
    found: dict[str, float] = {}
    before = len(problems)
    for key in INTR_FIELDS:
        if key not in blob:
            problems.append(f"{path}: {key}: missing")
            continue
        value = blob[key]
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value):
            problems.append(f"{path}: {key}: expected a finite number, got "
                            f"{shown(json.dumps(value))}")
            continue
        found[key] = float(value)
    skew = blob.get("_skew", 0.0)
    if not isinstance(skew, int | float) or isinstance(skew, bool) or skew != 0:
        problems.append(f"{path}: _skew: {shown(json.dumps(skew))}: only a skew of 0 (square "
                        "pixel axes) is supported")
    for key in ("_fx", "_fy", "_width", "_height"):
        if key in found and found[key] <= 0:
            problems.append(f"{path}: {key}: must be positive, got {found[key]:g}")
    if len(problems) > before:
        return None
    k = Intrinsics(int(found["_width"]), int(found["_height"]), found["_fx"], found["_fy"],
                   found["_cx"], found["_cy"])
    factor = _scale(k.width, k.height, width, height)
    if factor is None:
        problems.append(f"{path}: _width, _height: {k.width} x {k.height}, the depth image "
                        f"{width} x {height}: not the same aspect ratio")
        return None
    if factor != 1.0:
        k = Intrinsics(width, height, k.fx * factor, k.fy * factor, k.cx * factor,
                       k.cy * factor)
    if not (0 <= k.cx < width and 0 <= k.cy < height):
        problems.append(f"{path}: _cx, _cy: the principal point ({k.cx:g}, {k.cy:g}) lies "
                        f"outside the {width} x {height} depth image")
        return None
    return k


def _scale(w: int, h: int, to_w: int, to_h: int) -> float | None:
    """Return the factor that takes a ``w`` x ``h`` image to ``to_w`` x ``to_h`` (1.0 for the
    same size), or None when the two have different aspect ratios."""
    if (w, h) == (to_w, to_h):
        return 1.0
    sx, sy = to_w / w, to_h / h
    if abs(sx - sy) > SCALE_TOLERANCE * max(sx, sy):
        return None
    return 0.5 * (sx + sy)


def read_image(path: Path, shape: tuple[int, ...] | None, problems: list[str], flags: int,
               scale: bool = False) -> np.ndarray | None:
    """Return the image in ``path`` as OpenCV reads it with ``flags`` (colour as BGR), at the
    depth image's ``shape`` (H, W): with ``scale``, an image of the same aspect ratio at another
    size is resized to it; None after adding to ``problems`` why it cannot be used (unreadable,
    or another size). Never raises."""
    try:
        image = cv2.imread(str(path), flags)
    except (cv2.error, ValueError, OSError):  # a name OpenCV cannot take (a NUL in it)
        image = None
    if image is None:
        problems.append(f"{path}: not a readable image")
        return None
    if shape is None or image.shape[:2] == tuple(shape[:2]):
        return image
    h, w = shape[:2]
    factor = _scale(image.shape[1], image.shape[0], w, h) if scale else None
    if factor is None:
        why = ": not the same aspect ratio, so it cannot be registered by scaling" \
            if scale else ""
        problems.append(f"{path}: image is {image.shape[1]} x {image.shape[0]}, the depth "
                        f"image {w} x {h}{why}")
        return None
    shrink = factor < 1.0
    return cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)


def read_pose(path: Path) -> np.ndarray:
    """Return the camera pose T_world_camera (4 x 4) stored in ``path``: a 4 x 4 matrix in a
    ``.json`` or ``.npy`` file, or gqcnn's ``.tf`` text (``read_tf``).

    Raises ValueError naming the file when it holds no rigid transform, or OSError when it
    cannot be read.
    """
    if path.suffix.lower() == ".tf":
        pose = read_tf(path)
    else:
        try:
            if path.suffix == ".npy":
                pose = np.asarray(np.load(path), dtype=float)
            else:
                pose = np.asarray(json.loads(path.read_text()), dtype=float)
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: expected a 4 x 4 matrix of numbers ({err})") from None
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)) \
            or not np.allclose(pose[3], (0, 0, 0, 1)):
        raise ValueError(f"{path}: expected a 4 x 4 homogeneous transform, got shape "
                         f"{pose.shape}")
    R = pose[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-3) or np.linalg.det(R) < 0:
        raise ValueError(f"{path}: the rotation part is not orthonormal")
    return pose


def read_tf(path: Path) -> np.ndarray:
    """Return T_world_camera from gqcnn's ``.tf`` file ``path``: line 1 the from-frame, line 2
    the to-frame, line 3 the translation (m), lines 4-6 the rotation matrix's rows. The file maps
    from-frame points into the to-frame: a camera-to-world file (``phoxi`` / ``world``) is
    T_world_camera as it stands, and one whose from-frame is ``world`` is inverted.

    Raises ValueError naming the file and the line that is wrong, or OSError when it cannot be
    read.
    """
    lines = [line.strip() for line in path.read_text().splitlines() if line.strip()]
    if len(lines) != 6:
        raise ValueError(f"{path}: expected 6 lines (from-frame, to-frame, translation, three "
                         f"rotation rows), got {len(lines)}")
    rows = []
    for number, line in enumerate(lines[2:], start=3):
        try:
            row = [float(v) for v in line.split()]
        except ValueError:
            row = []
        if len(row) != 3 or not all(math.isfinite(v) for v in row):
            what = "the translation" if number == 3 else f"rotation row {number - 3}"
            raise ValueError(f"{path}: line {number}: expected {what} as 3 numbers, got "
                             f"{shown(line)}")
        rows.append(row)
    pose = np.eye(4)
    pose[:3, 3] = rows[0]
    pose[:3, :3] = rows[1:]
    R = pose[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-3) or np.linalg.det(R) < 0:
        raise ValueError(f"{path}: lines 4-6: the rotation matrix is not orthonormal")
    from_frame, to_frame = lines[0].lower(), lines[1].lower()
    if from_frame == "world" and to_frame != "world":
        pose = np.linalg.inv(pose)
    return pose
