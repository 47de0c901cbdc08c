"""A small web server, on 127.0.0.1 only, for labelling the proposed grasps of one frame.

Routes:

- ``GET /``: the page (``page.html``, self-contained: it loads nothing from elsewhere);
- ``GET /frame.json``: the frame's size, the label file's frame path, the operator and each
  candidate (``index`` from 0, best first; ``u``, ``v``, ``angle``, ``width_px``, ``depth``,
  ``quality``, ``object``);
- ``GET /scene.png`` and ``GET /depth.png``: the colour image and the depth drawn in false colour;
- ``GET /labels.json``: the lines saved on this frame so far (``{"saved": [...]}``);
- ``POST /label`` with a JSON body ``{"candidate": K, "label": "good"|"bad", "score": S,
  "correction": {"du": .., "dv": .., "dtheta": ..}}`` (at least one of the last three): the
  server fills in the grasp, object, frame, operator and time, checks the line and appends it to
  the label file; it answers ``{"saved": LINE, "count": N}``, or 400 with ``{"error": TEXT,
  "problems": [...]}`` naming each bad field.

Requests naming another host than 127.0.0.1 or localhost are refused (403), and so are POSTs
whose body is not declared JSON (415): a page on another site can then neither read this one
nor post labels to it.
"""

from __future__ import annotations

import json
import os
import threading
from dataclasses import asdict
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..skills.preference.labels import (
    SCHEMA,
    GraspLabel,
    LabelFrame,
    append_label,
    label_problems,
    now,
    read_labels,
)

HOST = "127.0.0.1"
"""The only address the server listens on."""
MAX_BODY_BYTES = 64 * 1024
REQUEST_FIELDS = ("candidate", "label", "score", "correction")


class RequestError(ValueError):
    """A label request that cannot be saved; ``problems`` names each bad field."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("; ".join(problems))


def _png(image_bgr: np.ndarray) -> bytes:
    ok, encoded = cv2.imencode(".png", image_bgr)
    if not ok:
        raise ValueError("cannot encode the image as PNG")
    return encoded.tobytes()


def depth_picture(depth_m: np.ndarray) -> np.ndarray:
    """Return the depth image (metres, holes as 0 or NaN) in false colour (BGR), near bright,
    holes black."""
    depth = np.nan_to_num(np.asarray(depth_m, np.float64))
    valid = depth > 0
    if not valid.any():
        return np.zeros((*depth.shape, 3), np.uint8)
    lo, hi = np.percentile(depth[valid], (1, 99))
    grey = np.clip((hi - depth) / max(hi - lo, 1e-6) * 255, 0, 255).astype(np.uint8)
    picture = cv2.applyColorMap(grey, cv2.COLORMAP_VIRIDIS)
    picture[~valid] = 0
    return picture


class LabellingServer:
    """Serves the labelling page of one frame and appends each judgement to a label file.

    ``frame_path`` is the frame's ``.npz`` (recorded in each line relative to the label file),
    ``frame`` its contents. ``port`` 0 takes a free port. ``start`` serves in a background
    thread; ``stop`` (or leaving a ``with`` block) shuts the server down.
    """

    def __init__(self, frame: LabelFrame, frame_path: Path, labels_path: Path, operator: str,
                 port: int = 0) -> None:
        """Raises LabelFileError when an existing label file has bad lines (appending to it
        would hide them), OSError when the port cannot be bound."""
        self.frame = frame
        self.labels_path = Path(labels_path)
        self.frame_name = Path(os.path.relpath(Path(frame_path).resolve(),
                                               self.labels_path.resolve().parent)).as_posix()
        self.operator = operator
        earlier = read_labels(self.labels_path) if self.labels_path.exists() else []
        self.saved: list[dict[str, Any]] = [label.as_dict() for label in earlier
                                            if label.frame == self.frame_name]
        self._lock = threading.Lock()
        self._pictures = {"/scene.png": _png(cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)),
                          "/depth.png": _png(depth_picture(frame.depth))}
        self._page = resources.files(__package__).joinpath("page.html").read_bytes()
        self._http = ThreadingHTTPServer((HOST, port), _Handler)
        self._http.daemon_threads = True
        self._http.app = self  # type: ignore[attr-defined]
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._http.server_address[1])

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://{HOST}:{self.port}/"

    def start(self) -> str:
        """Serve in a background thread; return the page's address."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._http.serve_forever, args=(0.1,),
                                            name="labelling-server", daemon=True)
            self._thread.start()
        return self.url

    def stop(self) -> None:
        """Stop serving and free the port; every saved line is already on disk."""
        if self._thread is not None:
            self._http.shutdown()
            self._thread.join()
            self._thread = None
        self._http.server_close()

    def __enter__(self) -> LabellingServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def description(self) -> dict[str, Any]:
        """Return what ``GET /frame.json`` answers: the frame and its candidates."""
        h, w = self.frame.depth.shape
        candidates = [{"index": n, **asdict(self.frame.grasp(n)),
                       "quality": float(self.frame.quality[n]),
                       "object": self.frame.object_of(n)}
                      for n in range(len(self.frame.candidates))]
        return {"width": w, "height": h, "frame": self.frame_name, "operator": self.operator,
                "labels": str(self.labels_path.name), "candidates": candidates}

    def record(self, request: Any) -> dict[str, Any]:
        """Check a label request (the body of ``POST /label``), append its line to the label
        file and return the line. Raises RequestError naming every bad field; OSError when the
        file cannot be written."""
        if not isinstance(request, dict):
            raise RequestError([f"expected a JSON object, got {json.dumps(request)[:60]}"])
        problems = [f"{name}: unknown field (expected {', '.join(REQUEST_FIELDS)})"
                    for name in request if name not in REQUEST_FIELDS]
        index = request.get("candidate")
        count = len(self.frame.candidates)
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < count:
            problems.append(f"candidate: {json.dumps(index)} is no candidate index (0 to "
                            f"{count - 1})")
            raise RequestError(problems)
        line = {"schema": SCHEMA, "frame": self.frame_name, "object": self.frame.object_of(index),
                "grasp": asdict(self.frame.grasp(index))}
        line.update({k: request[k] for k in ("label", "score", "correction") if k in request})
        line.update(operator=self.operator, time=now())
        problems += label_problems(line)
        if problems:
            raise RequestError(problems)
        label = GraspLabel.from_dict(line)
        with self._lock:
            append_label(self.labels_path, label)
            self.saved.append(label.as_dict())
        return label.as_dict()


class _Handler(BaseHTTPRequestHandler):
    """One request to the labelling server."""

    server_version = "executive-labelling"

    @property
    def app(self) -> LabellingServer:
        return self.server.app  # type: ignore[attr-defined]

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - the base's name
        """Keep the terminal quiet: the page shows what was saved."""

    def _send(self, status: int, body: bytes, kind: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, value: Any) -> None:
        self._send(status, json.dumps(value).encode("utf-8"), "application/json")

    def _refuse(self, status: HTTPStatus, problems: list[str]) -> None:
        self._json(status, {"error": "; ".join(problems), "problems": problems})

    def _host_allowed(self) -> bool:
        host = self.headers.get("Host", "")
        allowed = {f"{HOST}:{self.app.port}", f"localhost:{self.app.port}"}
        if host in allowed:
            return True
        self._refuse(HTTPStatus.FORBIDDEN, [f"Host: '{host}' is not this server"])
        return False

    def do_GET(self) -> None:  # noqa: N802 - the base class's name
        if not self._host_allowed():
            return
        path = self.path.split("?", 1)[0]
        if path in ("/", "/index.html"):
            self._send(HTTPStatus.OK, self.app._page, "text/html; charset=utf-8")
        elif path == "/frame.json":
            self._json(HTTPStatus.OK, self.app.description())
        elif path == "/labels.json":
            self._json(HTTPStatus.OK, {"saved": self.app.saved})
        elif path in self.app._pictures:
            self._send(HTTPStatus.OK, self.app._pictures[path], "image/png")
        else:
            self._refuse(HTTPStatus.NOT_FOUND, [f"{path}: no such page"])

    def do_POST(self) -> None:  # noqa: N802 - the base class's name
        if not self._host_allowed():
            return
        if self.path.split("?", 1)[0] != "/label":
            self._refuse(HTTPStatus.NOT_FOUND, [f"{self.path}: labels are posted to /label"])
            return
        kind = self.headers.get("Content-Type", "")
        if kind.split(";")[0].strip().lower() != "application/json":
            self._refuse(HTTPStatus.UNSUPPORTED_MEDIA_TYPE,
                         [f"Content-Type: '{kind}': send the label as application/json"])
            return
        try:
            length = int(self.headers.get("Content-Length", ""))
        except ValueError:
            self._refuse(HTTPStatus.LENGTH_REQUIRED, ["Content-Length: missing"])
            return
        if not 0 <= length <= MAX_BODY_BYTES:
            self._refuse(HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                         [f"Content-Length: {length} bytes; at most {MAX_BODY_BYTES}"])
            return
        try:
            request = json.loads(self.rfile.read(length).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            self._refuse(HTTPStatus.BAD_REQUEST, [f"body: not JSON ({err})"])
            return
        try:
            line = self.app.record(request)
        except RequestError as err:
            self._refuse(HTTPStatus.BAD_REQUEST, err.problems)
            return
        except OSError as err:
            self._refuse(HTTPStatus.INTERNAL_SERVER_ERROR,
                         [f"{self.app.labels_path}: cannot append ({err.strerror or err})"])
            return
        self._json(HTTPStatus.OK, {"saved": line, "count": len(self.app.saved)})


__all__ = ["HOST", "LabellingServer", "RequestError", "depth_picture"]
