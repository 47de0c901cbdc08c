"""The labelling page: served on 127.0.0.1, driven in a real headless browser, each judgement a
line of the label file; and ``executive label`` on a simulated scene and on bad input."""

import http.client
import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from test_diagnosis_report import _browser

from executive.cli import main
from executive.labelling import LabellingServer
from executive.skills.preference.labels import read_frame, read_labels, write_frame

W, H = 160, 120


@pytest.fixture
def frame_file(tmp_path) -> Path:
    """A small synthetic frame: a grey floor with one bright box and three candidates."""
    rgb = np.full((H, W, 3), 90, np.uint8)
    rgb[40:80, 50:110] = (200, 180, 60)
    depth = np.full((H, W), 0.97, np.float32)
    depth[40:80, 50:110] = 0.93
    candidates = np.array([[80.0, 60.0, 0.0, 50.0, 0.93], [60.0, 50.0, 1.2, 40.0, 0.93],
                           [100.0, 70.0, -0.6, 45.0, 0.94]])
    return write_frame(tmp_path / "frames" / "box.npz", rgb, depth, (150.0, 150.0, 80.0, 60.0),
                       candidates, np.array([0.9, 0.7, 0.4]), np.eye(4),
                       objects=np.array([0, 0, 1]))


@pytest.fixture
def server(frame_file, tmp_path):
    with LabellingServer(read_frame(frame_file), frame_file, tmp_path / "labels.jsonl",
                         "tester") as running:
        yield running


def post(server, body, kind="application/json", host=None):
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    headers = {"Content-Type": kind}
    if host:
        headers["Host"] = host
    data = body if isinstance(body, bytes) else json.dumps(body).encode()
    connection.request("POST", "/label", data, headers)
    answer = connection.getresponse()
    reply = json.loads(answer.read())
    connection.close()
    return answer.status, reply


def test_the_server_saves_good_posts_and_names_what_is_wrong_with_bad_ones(server, tmp_path):
    assert server.url.startswith("http://127.0.0.1:") and server.port > 0
    with urllib.request.urlopen(server.url + "frame.json", timeout=10) as answer:
        described = json.loads(answer.read())
    assert (described["width"], described["height"], described["frame"]) == (W, H,
                                                                              "frames/box.npz")
    assert [c["object"] for c in described["candidates"]] == [0, 0, 1]
    status, reply = post(server, {"candidate": 2, "score": 0.3})
    assert status == 200 and reply["count"] == 1 and reply["saved"]["object"] == 1
    for body, named in [({"candidate": 7, "label": "good"}, "candidate: 7"),
                        ({"candidate": 0, "score": 1.5}, "score: 1.5 is outside [0, 1]"),
                        ({"candidate": 0}, "none given"),
                        ({"candidate": 0, "label": "fine", "extra": 1}, "extra: unknown field"),
                        ({"candidate": 0, "correction": {"du": 1, "dv": 2}},
                         "correction.dtheta: missing"),
                        (b"{broken", "body: not JSON"), ([1, 2], "expected a JSON object")]:
        status, reply = post(server, body)
        assert status == 400 and named in reply["error"], (body, reply)
    assert post(server, {"candidate": 0, "label": "good"}, kind="text/plain")[0] == 415
    assert post(server, {"candidate": 0, "label": "good"}, host="evil.example:80")[0] == 403
    labels = read_labels(tmp_path / "labels.jsonl")
    assert len(labels) == 1 and labels[0].score == 0.3 and labels[0].operator == "tester"
    assert labels[0].frame_path(tmp_path / "labels.jsonl") == tmp_path / "frames" / "box.npz"


def _wait_for_lines(path: Path, count: int, timeout_s: float = 10.0) -> list[dict]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists():
            lines = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
            if len(lines) >= count:
                return lines
        time.sleep(0.05)
    raise AssertionError(f"{path}: fewer than {count} lines after {timeout_s} s")


def test_the_page_labels_grasps_in_a_headless_browser(server, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.support.ui import WebDriverWait

    labels = tmp_path / "labels.jsonl"
    browser = _browser()
    try:
        browser.set_window_size(1200, 900)
        browser.get(server.url)
        assert browser.title == "Grasp labels"
        WebDriverWait(browser, 10).until(lambda b: b.find_elements("id", "good-3"))
        assert len(browser.find_elements("css selector", "#grasps .grasp")) == 3
        width = browser.execute_script(
            "const i = new Image(); i.src = 'scene.png'; await i.decode(); return i.naturalWidth;")
        assert width == W

        browser.find_element("id", "good-1").click()
        first = _wait_for_lines(labels, 1)[0]
        assert first["label"] == "good" and first["grasp"]["u"] == 80.0
        WebDriverWait(browser, 10).until(
            lambda b: "Saved candidate 1: good" in b.find_element("id", "status").text)

        browser.execute_script(
            "const s = document.getElementById('score-2'); s.value = '0.7';"
            "s.dispatchEvent(new Event('input'));")
        assert browser.find_element("id", "score-value-2").text == "0.70"
        browser.find_element("id", "save-score-2").click()
        second = _wait_for_lines(labels, 2)[1]
        assert second["score"] == 0.7 and "label" not in second and second["grasp"]["v"] == 50.0

        centre = browser.find_element("css selector", "#grasp-3 .handle-centre")
        ActionChains(browser).click_and_hold(centre).move_by_offset(25, 0).release().perform()
        du = float(browser.find_element("id", "du-3").get_attribute("value"))
        assert du > 1.0
        browser.find_element("id", "save-correction-3").click()
        third = _wait_for_lines(labels, 3)[2]
        assert third["correction"]["du"] == pytest.approx(du, abs=0.06)
        assert third["correction"]["dtheta"] == pytest.approx(0.0, abs=1e-9)
        assert third["object"] == 1

        WebDriverWait(browser, 10).until(
            lambda b: len(b.find_elements("css selector", "#saved li")) == 3)
        severe = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert severe == []
    finally:
        browser.quit()
    assert [x.label for x in read_labels(labels)] == ["good", None, None]


def test_label_serves_a_simulated_scene_until_ctrl_c(tmp_path):
    labels = tmp_path / "out" / "labels.jsonl"
    command = [sys.executable, "-m", "executive.cli", "label", "seed:3", "--no-browser",
               "--labels", str(labels), "--candidates", "4", "--operator", "tester"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        line = process.stdout.readline()  # printed once the page is served
        assert "http://127.0.0.1:" in line, (line, process.stderr.read() if
                                             process.poll() is not None else "")
        url = line.split("open ")[1].split()[0]
        with urllib.request.urlopen(url + "frame.json", timeout=10) as answer:
            described = json.loads(answer.read())
        assert described["frame"] == "seed3.npz" and 1 <= len(described["candidates"]) <= 4
        frame = read_frame(labels.parent / "seed3.npz")
        assert frame.rgb.shape == (480, 640, 3) and frame.camera_pose is not None
        assert 0.8 < float(np.median(frame.candidates[:, 4])) < 1.1  # the objects, ~0.95 m off
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, err
    assert "stopped: 0 labels" in out and "Traceback" not in err


def test_bad_input_is_named_and_exits_2_without_a_traceback(tmp_path, capsys):
    labels = str(tmp_path / "labels.jsonl")
    cases = [(["label", "seed:abc", "--labels", labels], "SCENE_OR_FRAME: 'seed:abc'"),
             (["label", str(tmp_path / "gone.npz"), "--labels", labels], "gone.npz': no such file"),
             (["label", "--port", "70000", "seed:1"], "70000 is no port")]
    (tmp_path / "junk.npz").write_bytes(b"\x00" * 10)
    cases.append((["label", str(tmp_path / "junk.npz"), "--labels", labels],
                  f"{tmp_path / 'junk.npz'}: not a readable .npz"))
    np.savez(tmp_path / "part.npz", rgb=np.zeros((4, 4, 3), np.uint8))
    cases.append((["label", str(tmp_path / "part.npz"), "--labels", labels],
                  f"{tmp_path / 'part.npz'}: depth: missing"))
    (tmp_path / "depth.npy").write_bytes(b"")
    cases.append((["label", str(tmp_path / "depth.npy"), "--labels", labels],
                  "--intrinsics: needed"))
    for argv, named in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert named in err and "Traceback" not in err, (argv, err)
    Path(labels).write_text('{"schema": "executive.grasp_labels/1"}\n')
    assert main(["label", "seed:1", "--labels", labels]) == 2
    assert f"{labels}:1: frame: missing" in capsys.readouterr().err
