"""``make fuzz``: thousands of generated bad inputs, run in this process; none may escape as a
traceback.

    python tests/fuzz.py [--inputs 10000] [--seed 0]

The inputs, by kind (their shares of ``--inputs``):

- ``mission``: a packaged mission damaged (keys, types, values, syntax, encodings, aliases,
  tags: ``bad_input_strategies.damaged``), loaded and validated with its reality files;
- ``reality``: a packaged reality file damaged the same way, loaded;
- ``text``: text edits alone to either, loaded as both;
- ``validate``: a damaged mission through ``executive validate``;
- ``flags``: a command line of any command with one bad flag (``bad_flags.bad_lines``),
  through the command line's ``main`` with nothing allowed to start;
- ``plan_frame``: a depth file of any shape, dtype and values, or no .npy at all, with any
  intrinsics text, a mask image and a camera pose file, read as ``grasp plan`` reads them;
- ``perceive_frame``: the same depth with a colour image of any size, channels and depth, or
  junk, read as ``perceive`` reads them.

Each input must load, or be refused with the project's own error: ConfigError with located,
readable problems for files (exit 2 through ``main``, nothing on stderr that looks like a
traceback), FrameError for frames, exit 2 naming the flag for flags. Anything else (another
exception, an unlocated problem, a bad flag accepted, work started, an input over 5 s) is a
failure; the summary prints the counts, the first failures and the slowest input, and the exit
status is 1 when there is any failure.
"""

from __future__ import annotations

import argparse
import faulthandler
import json
import sys
import tempfile
import time
import traceback
import warnings
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from bad_flags import Place, bad_lines, flags, names_the_flag, run_cli, warm_up
from bad_input_strategies import MISSIONS, REALITIES, check_problems, damaged
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st
from test_recorded_frame_properties import depth_files

from executive.configfile import ConfigError
from executive.mission import load_mission, validate
from executive.skills.grasping.recorded import FrameError, read_frame
from executive.world.reality import load_reality

SHARES = {"mission": 0.28, "reality": 0.2, "text": 0.1, "validate": 0.08, "flags": 0.18,
          "plan_frame": 0.09, "perceive_frame": 0.07}
"""Each kind's share of the inputs."""
LIMIT_S = 5.0
"""The longest one input may take."""
HANG_S = 30.0
"""How long one input may run before the stacks of the process are printed."""


@dataclass
class Tally:
    """What the run found: inputs by kind and outcome, failures, the slowest input."""

    tried: Counter = field(default_factory=Counter)
    refused: Counter = field(default_factory=Counter)
    failures: list[tuple[str, str, str]] = field(default_factory=list)
    """(kind, failure class, what happened) of each failure."""
    failure_kinds: Counter = field(default_factory=Counter)
    slowest: tuple[float, str, str] = (0.0, "", "")

    def note(self, kind: str, seconds: float, what: str, refused: bool) -> None:
        """Count one input of ``kind`` that took ``seconds``."""
        self.tried[kind] += 1
        self.refused[kind] += refused
        if seconds > self.slowest[0]:
            self.slowest = (seconds, kind, what)
        if seconds > LIMIT_S:
            self.fail(kind, "slow", f"{seconds:.1f} s: {what}")

    def fail(self, kind: str, why: str, what: str) -> None:
        """Record a failure of class ``why`` (traceback, unlocated, accepted, slow...)."""
        self.failure_kinds[why] += 1
        self.failures.append((kind, why, what[:2000]))


def _exception(tally: Tally, kind: str, err: BaseException, what: str) -> None:
    text = "".join(traceback.format_exception(type(err), err, err.__traceback__)[-6:])
    tally.fail(kind, "traceback", f"{what}\n{text}")


def _load_files(tally: Tally, kind: str, path: Path, loaders) -> None:
    started = time.perf_counter()
    refused = False
    for load in loaders:
        try:
            problems = load(path)
            if isinstance(problems, list) and problems:  # validate returns its problems
                check_problems(problems)
                refused = True
        except ConfigError as err:
            refused = True
            try:
                assert err.problems, "a ConfigError without problems"
                check_problems(err.problems)
            except AssertionError as bad:
                tally.fail(kind, "unlocated", f"{path.read_bytes()[:300]!r}: {bad}")
        except AssertionError as bad:
            tally.fail(kind, "unlocated", f"{path.read_bytes()[:300]!r}: {bad}")
        except Exception as err:  # noqa: BLE001 - any other exception is a traceback
            _exception(tally, kind, err, repr(path.read_bytes()[:300]))
    tally.note(kind, time.perf_counter() - started, repr(path.read_bytes()[:120]), refused)


def _validated(path: Path) -> list:
    return validate([path])


IMAGE_SHAPES = st.one_of(
    st.tuples(st.integers(1, 64), st.integers(1, 64)),
    st.tuples(st.integers(1, 64), st.integers(1, 64), st.sampled_from([1, 2, 3, 4])),
    st.sampled_from([(480, 640, 3), (240, 320, 3), (12, 12, 3), (960, 1280, 3), (1, 1)]))
JUNK_IMAGES = [b"", b"\x89PNG\r\n\x1a\n", b"not an image", bytes(range(256)) * 4]


@st.composite
def image_files(draw) -> bytes:
    """Return the bytes of an image file: a PNG of a drawn shape and bit depth, or junk."""
    if draw(st.integers(0, 5)) == 0:
        return draw(st.sampled_from(JUNK_IMAGES))
    shape = draw(IMAGE_SHAPES)
    dtype = draw(st.sampled_from([np.uint8, np.uint8, np.uint16]))
    fill = draw(st.sampled_from(["zeros", "full", "random"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    top = np.iinfo(dtype).max
    image = (np.zeros(shape, dtype) if fill == "zeros" else np.full(shape, top, dtype)
             if fill == "full" else rng.integers(0, top, shape, dtype=dtype, endpoint=True))
    try:
        ok, data = cv2.imencode(".png", image)
    except cv2.error:  # two channels: no PNG holds them; the file is then the raw pixels
        return image.tobytes()
    return data.tobytes() if ok else b""


POSES = st.one_of(
    st.recursive(st.one_of(st.floats(allow_nan=True), st.integers(), st.text(max_size=3),
                           st.none()), lambda inner: st.lists(inner, max_size=5), max_leaves=30)
    .map(lambda v: json.dumps(v).encode()),
    st.just(json.dumps(np.eye(4).tolist()).encode()),
    st.sampled_from([b"", b"{", b"[[1,2],[3,4]]", b"\x93NUMPY"]))
"""Camera pose files (.json): nested lists of anything, the identity, junk."""


def _read_frame(tally: Tally, kind: str, folder: Path, depth: tuple[bytes, str],
                rgb: bytes | None, mask: bytes | None, pose: bytes | None) -> None:
    data, intrinsics = depth
    paths = {"depth": folder / f"{kind}_depth.npy", "rgb": folder / f"{kind}_rgb.png",
             "mask": folder / f"{kind}_mask.png", "pose": folder / f"{kind}_pose.json"}
    paths["depth"].write_bytes(data)
    for name, content in (("rgb", rgb), ("mask", mask), ("pose", pose)):
        if content is not None:
            paths[name].write_bytes(content)
    what = f"depth {data[:80]!r}, intrinsics {intrinsics!r}"
    started = time.perf_counter()
    refused = False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            read_frame(paths["depth"], intrinsics, paths["rgb"] if rgb is not None else None,
                       paths["mask"] if mask is not None else None,
                       paths["pose"] if pose is not None else None)
        except FrameError as err:
            refused = True
            if not err.problems or not all(isinstance(p, str) and p for p in err.problems):
                tally.fail(kind, "unlocated", f"{what}: {err.problems!r}")
        except Exception as err:  # noqa: BLE001 - any other exception is a traceback
            _exception(tally, kind, err, what)
    tally.note(kind, time.perf_counter() - started, what, refused)


def _flag_line(tally: Tally, line) -> None:
    outcome = run_cli(list(line.argv))
    what = " ".join(line.argv)
    if outcome.traceback:
        tally.fail("flags", "traceback", f"{what}\n{outcome.escaped!r}\n{outcome.err[-800:]}")
    elif outcome.escaped is not None:
        tally.fail("flags", "started", f"{what}: {outcome.escaped!r}")
    elif outcome.status != 2:
        tally.fail("flags", "accepted", f"{what}: exit {outcome.status}")
    elif not names_the_flag(line, outcome.err):
        tally.fail("flags", "unnamed", f"{what}: {outcome.err[:300]}")
    tally.note("flags", outcome.seconds, what, outcome.status == 2)


def run(inputs: int, seed: int, folder: Path, kinds: list[str] | None = None) -> Tally:
    """Run about ``inputs`` generated inputs, shared among ``kinds`` (default: all of them);
    return the tally."""
    tally = Tally()
    shares = {k: v for k, v in SHARES.items() if kinds is None or k in kinds}
    place = Place(folder / "place")
    every_flag = flags()
    quotas = {kind: max(1, round(share / sum(shares.values()) * inputs))
              for kind, share in shares.items()}

    def runner(kind: str, strategy: st.SearchStrategy, body) -> None:
        if kind not in quotas:
            return
        @hypothesis_seed(seed)
        @settings(max_examples=quotas[kind], database=None, deadline=None,
                  phases=[Phase.generate], suppress_health_check=list(HealthCheck))
        @given(value=strategy)
        def each(value) -> None:
            # an input still running after HANG_S prints every thread's stack: a hang shows
            # where it is stuck
            faulthandler.dump_traceback_later(HANG_S)
            try:
                body(value)
            finally:
                faulthandler.cancel_dump_traceback_later()

        started = time.perf_counter()
        each()
        print(f"  {kind:<15} {tally.tried[kind]:6d} inputs in {time.perf_counter() - started:6.1f}"
              f" s, {len(tally.failures)} failures so far", flush=True)

    def file_body(kind: str, loaders):
        def body(data: bytes) -> None:
            path = folder / f"{kind}.yaml"
            path.write_bytes(data)
            _load_files(tally, kind, path, loaders)
        return body

    def validate_body(data: bytes) -> None:
        path = folder / "validated.yaml"
        path.write_bytes(data)
        outcome = run_cli(["validate", str(path)])
        if outcome.traceback or outcome.status not in (0, 2):
            tally.fail("validate", "traceback", f"{data[:300]!r}: exit {outcome.status}, "
                       f"{outcome.escaped!r}\n{outcome.err[-800:]}")
        tally.note("validate", outcome.seconds, repr(data[:120]), outcome.status == 2)

    runner("mission", damaged(MISSIONS), file_body("mission", [load_mission, _validated]))
    runner("reality", damaged(REALITIES), file_body("reality", [load_reality]))
    runner("text", damaged(MISSIONS + REALITIES, text_only=True),
           file_body("text", [load_mission, load_reality]))
    runner("validate", damaged(MISSIONS), validate_body)
    runner("flags", bad_lines(place, every_flag), lambda line: _flag_line(tally, line))
    runner("plan_frame", st.tuples(depth_files(), st.none() | image_files(),
                                   st.none() | image_files(), st.none() | POSES),
           lambda v: _read_frame(tally, "plan_frame", folder, *v))
    runner("perceive_frame", st.tuples(depth_files(), image_files(), st.none() | POSES),
           lambda v: _read_frame(tally, "perceive_frame", folder, v[0], v[1], None, v[2]))
    return tally


def report(tally: Tally, seconds: float) -> int:
    """Print the summary of ``tally``; return the exit status (1 when anything failed)."""
    total = sum(tally.tried.values())
    print(f"\nfuzz: {total} generated bad inputs in {seconds / 60:.1f} min, in-process")
    for kind, count in tally.tried.items():
        print(f"  {kind:<15} {count:6d} tried, {tally.refused[kind]:6d} refused with a located "
              f"error, {count - tally.refused[kind]:6d} loaded")
    tracebacks = tally.failure_kinds["traceback"]
    print(f"  tracebacks: {tracebacks}; other failures: "
          f"{dict(tally.failure_kinds - Counter(traceback=tracebacks)) or 'none'}")
    slow_s, slow_kind, slow_what = tally.slowest
    print(f"  slowest input: {slow_s:.2f} s ({slow_kind}: {slow_what[:160]})")
    for kind, why, what in tally.failures[:15]:
        print(f"\n--- {kind}: {why}\n{what}")
    return 1 if tally.failures else 0


def main(argv: list[str] | None = None) -> int:
    """Run the fuzz; return 0 when no input failed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=10_000, help="about how many inputs")
    parser.add_argument("--seed", type=int, default=0, help="of the generation")
    parser.add_argument("--kinds", default=",".join(SHARES),
                        help=f"comma-separated kinds to run (default: {','.join(SHARES)})")
    args = parser.parse_args(argv)
    warm_up()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="fuzz_") as folder:
        tally = run(args.inputs, args.seed, Path(folder), args.kinds.split(","))
    return report(tally, time.perf_counter() - started)


if __name__ == "__main__":
    sys.stdout.reconfigure(errors="backslashreplace")  # type: ignore[union-attr]
    sys.exit(main())
