"""Bad input, by generation: ``grasp plan``'s recorded frames, read by ``read_frame``.

Depth arrays of any shape (0-D to 4-D, (H, W, 1) among them), dtype (floats of every width,
integers, bool, complex, text, dates, records, Python objects) and values (NaN, infinities,
negatives, values too small for float32 or too large for anything), saved as .npy, and files
that are no .npy at all, with intrinsics strings of any text: ``read_frame`` returns a usable
frame or raises FrameError (which ``grasp plan`` prints, exit 2) with every problem naming its
file or flag; ``parse_intrinsics`` returns intrinsics inside the image or raises ValueError
naming --intrinsics. Never another exception, and no warning either (a warning is noise on a
command's output, and an error under ``-W error``). Reading starts no simulation.
"""

import io
import math
import pickle
import warnings

import numpy as np
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from executive.skills.grasping.recorded import FrameError, parse_intrinsics, read_frame

SETTINGS = {"deadline": 1000, "database": None,
            "suppress_health_check": [HealthCheck.too_slow]}

DTYPES = ["float16", "float32", "float64", "longdouble", ">f8", "int8", "int16", "int32",
          "int64", "uint8", "uint16", "uint32", "uint64", "bool", "complex64", "complex128",
          "object", "<U6", "S4", "datetime64[D]", "timedelta64[s]", "f8,i4"]

SPECIAL = [0.0, -0.0, math.nan, math.inf, -math.inf, -1.0, -1e300, 1e-300, 1e-45, 1e-39,
           3.5e38, 1e300, 65504.0, 1500.0, 10.0, 10.000001]
"""Values that have broken depth readers: holes, infinities, negatives, values float32 cannot
hold (too small: they read as 0; too large: they overflow), millimetres."""

CLEAN = st.sampled_from([0.85, 0.9, 0.9, 0.9, 1.2, 2.5, 9.99, 0.0, -1.0, math.nan, 1e-300])
"""Depths a frame can be planned on: some, with holes written every way (0, negative, NaN, too
small for float32)."""
DEPTHS = st.one_of(CLEAN, st.sampled_from(SPECIAL),
                   st.floats(allow_nan=True, allow_infinity=True, width=64))

SHAPES = st.one_of(
    st.tuples(st.integers(1, 12), st.integers(1, 12)),
    st.tuples(st.integers(1, 12), st.integers(1, 12), st.just(1)),
    st.lists(st.integers(0, 5), min_size=0, max_size=4).map(tuple),
)


def _stored(values: list[float], shape: tuple[int, ...], dtype: str) -> np.ndarray:
    """Return ``values`` as an array of ``shape`` and ``dtype``, cast the way a careless
    recorder would (NaN into integers and all)."""
    floats = np.array(values, dtype=np.float64).reshape(shape)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        if dtype == "object":
            return np.array([None if math.isnan(v) else v for v in values],
                            dtype=object).reshape(shape)
        if dtype.startswith("complex"):
            return (floats + 1j * np.flip(floats)).astype(dtype)
        if dtype.startswith(("datetime", "timedelta")):
            return np.nan_to_num(floats, posinf=0, neginf=0).astype(np.int64).astype(dtype)
        if dtype == "f8,i4":
            return np.zeros(shape, dtype=dtype)
        return floats.astype(dtype)


@st.composite
def depth_files(draw) -> tuple[bytes, str]:
    """Return the bytes of a depth file and an intrinsics string: mostly an .npy array of a
    drawn shape, dtype and values (clean ones half the time, so that many frames are read),
    sometimes a file that is no .npy of one array."""
    if draw(st.integers(0, 9)) == 0:
        return draw(st.sampled_from(NOT_NPY)), draw(intrinsics_texts())
    shape = draw(SHAPES)
    values = draw(st.lists(draw(st.sampled_from([CLEAN, DEPTHS])), min_size=math.prod(shape),
                           max_size=math.prod(shape)))
    buffer = io.BytesIO()
    dtype = draw(st.sampled_from(["float64"] * len(DTYPES) + DTYPES))
    np.save(buffer, _stored(values, shape, dtype), allow_pickle=True)
    height, width = (shape + (1, 1))[:2] if len(shape) >= 2 else (12, 12)
    return buffer.getvalue(), draw(intrinsics_texts(max(width, 1), max(height, 1)))


def _npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def _npz() -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, depth=np.full((4, 4), 0.9))
    return buffer.getvalue()


def _header_promising(shape: tuple[int, ...]) -> bytes:
    header = f"{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}".encode()
    header += b" " * (118 - len(header)) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header + b"\x00" * 64


NOT_NPY = [b"", b"\x93NUMPY", b"hello, depth", b"0.9 0.9\n0.9 0.9\n", _npz(),
           _npy(np.full((40, 40), 0.9))[:300], _header_promising((100_000, 100_000)),
           _header_promising((-1, 4)), pickle.dumps(np.full((4, 4), 0.9)),
           b"\x89PNG\r\n\x1a\n" + bytes(64)]
"""Files handed over as depth that are no .npy of one array: empty, cut short, an .npz
archive, text, a pickle, a PNG, a header promising 80 GB or a negative size."""

TOKENS = ["537.49", "536.6", "319.97", "244.55", "0", "-1", "1", "5.5", "nan", "inf", "-inf",
          "1e999", "1e-320", "0x10", " 2 ", "1_0", "", "abc", "\x00", "\x1b[2J", "+3", "٣"]


@st.composite
def intrinsics_texts(draw, width: int = 12, height: int = 12) -> str:
    """Return an intrinsics string: fx,fy,cx,cy inside or outside a ``width`` x ``height``
    image, a list of odd tokens, or any text."""
    kind = draw(st.integers(0, 3))
    if kind == 0:
        fx, fy = (draw(st.floats(0.1, 2000)) for _ in range(2))
        cx, cy = draw(st.floats(0, width)), draw(st.floats(0, height))
        return f"{fx},{fy},{cx},{cy}"
    if kind == 1:
        return ",".join(draw(st.lists(st.sampled_from(TOKENS), min_size=0, max_size=6)))
    if kind == 2:
        return ",".join(repr(draw(st.floats())) for _ in range(draw(st.integers(3, 5))))
    return draw(st.text(max_size=40))


def _readable(message: str) -> bool:
    return bool(message) and not any(ord(c) < 32 or c == "\x7f" for c in message)


K = "1,1,0.5,0.5"


@settings(max_examples=200, **SETTINGS)
@given(file=depth_files())
# each of these used to escape read_frame as another exception (a traceback from grasp plan)
@example(file=(b"", K))  # EOFError
@example(file=(_npz(), K))  # AttributeError: an NpzFile has no astype
@example(file=(_npy(np.full((2, 2), 0.9 + 0.1j)), K))  # ComplexWarning
@example(file=(_npy(np.full((3, 3), 1e-300)), K))  # ValueError from fill_holes
@example(file=(_header_promising((100_000, 100_000)), K))  # MemoryError
@example(file=(_npy(np.full((2, 2), 1e300)), K))  # overflow casting to float32
@example(file=(_npy(np.array([[0.9, -1e300]])), K))  # the same, from a hole written -1e300
@example(file=(_npy(np.full((2, 2), 0.9)), "\x1b[2J,1,1,1"))  # printed raw
def test_read_frame_returns_a_frame_or_a_frame_error_naming_the_file_for_any_depth_file(
        file, tmp_path_factory):
    data, intrinsics = file
    path = tmp_path_factory.getbasetemp() / "generated_depth.npy"
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            recorded = read_frame(path, intrinsics)
        except FrameError as err:
            event("refused")
            assert err.problems
            for problem in err.problems:
                assert problem.startswith((f"{path}: ", "--intrinsics: ")), problem
                assert _readable(problem), repr(problem)
            return
    event("read")
    depth = recorded.frame.depth_m
    assert depth.ndim == 2 and depth.size and np.isfinite(depth).all()
    assert recorded.picture.shape == (*depth.shape, 3) and recorded.picture.dtype == np.uint8
    k = recorded.frame.intrinsics
    assert (k.height, k.width) == depth.shape
    assert np.isfinite(recorded.frame.T_world_camera).all()


@settings(max_examples=200, **SETTINGS)
@given(size=st.tuples(st.integers(1, 4000), st.integers(1, 4000)), data=st.data())
def test_parse_intrinsics_returns_intrinsics_inside_the_image_or_a_value_error_naming_the_flag(
        size, data):
    width, height = size
    text = data.draw(intrinsics_texts(width, height))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            k = parse_intrinsics(text, width, height)
        except ValueError as err:
            assert str(err).startswith("--intrinsics: ") and _readable(str(err)), repr(err)
            return
    assert (k.width, k.height) == (width, height)
    assert all(math.isfinite(v) for v in (k.fx, k.fy, k.cx, k.cy))
    assert k.fx > 0 and k.fy > 0 and 0 <= k.cx < width and 0 <= k.cy < height
