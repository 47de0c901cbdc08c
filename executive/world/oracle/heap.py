"""Heaps for grasp data: objects dropped on a bare floor, seen by free virtual cameras.

A heap is its own pybullet client with no robot in it (a robot's meshes slow every frame). The
objects are machine-shop objects, random compound shapes, random adversarial shapes (arcs,
hooks, handles, mallets, brackets: ``training_shapes``) and meshes from pybullet's random set
that the benchmark does not use. The benchmark set is never used, so that the grasp experiment
tests objects the network has not seen.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pybullet as p

from ...robot.camera import XTION, Intrinsics
from ..camera import render
from ..catalogue.objects import MACHINE_SHOP
from ..catalogue.shapes import ObjectSpec, Part, box, cylinder, make_spec, spawn, sphere
from ..layout import build_floor
from ..reality import Reality
from .training_shapes import random_adversarial, random_irregular

DROP_HEIGHT_M = 0.15
HEAP_RADIUS_M = 0.12
TIME_STEP_S = 1.0 / 240.0


def random_shape(rng: np.random.Generator, index: int) -> ObjectSpec:
    """Return a random compound of one to three boxes, cylinders and spheres, 1-12 cm across."""
    parts: list[Part] = []
    for k in range(int(rng.integers(1, 4))):
        kind = rng.choice(("box", "box", "cylinder", "sphere"))
        pos = (0.0, 0.0, 0.0) if k == 0 else tuple(rng.uniform(-0.03, 0.03, 3) * (1, 1, 0.3))
        rpy = (float(rng.choice((0.0, np.pi / 2))), 0.0, float(rng.uniform(-np.pi, np.pi)))
        if kind == "box":
            half = rng.uniform((0.005, 0.008, 0.004), (0.06, 0.03, 0.03))
            parts.append(box(*half, pos=pos, rpy=rpy))
        elif kind == "cylinder":
            parts.append(cylinder(float(rng.uniform(0.006, 0.035)),
                                  float(rng.uniform(0.01, 0.12)), pos=pos, rpy=rpy))
        else:
            parts.append(sphere(float(rng.uniform(0.01, 0.035)), pos))
    volume = sum(np.prod(q.size) for q in parts)
    mass = float(np.clip(volume * 2000.0, 0.02, 0.6))
    colour = tuple(rng.uniform(0.2, 0.9, 3))
    return make_spec(f"random_{index}", "random compound", parts, mass,
                     float(rng.uniform(0.4, 0.8)), colour, cls="scrap")


def heap_objects(count: int, rng: np.random.Generator) -> list[ObjectSpec]:
    """Return ``count`` objects for a heap: about 40 % machine-shop objects, 25 % random
    compounds, 20 % random adversarial shapes and 15 % meshes from the random set."""
    chosen = []
    for k in range(count):
        draw = rng.random()
        if draw < 0.40:
            chosen.append(MACHINE_SHOP[int(rng.integers(len(MACHINE_SHOP)))])
        elif draw < 0.65:
            chosen.append(random_shape(rng, k))
        elif draw < 0.85:
            chosen.append(random_adversarial(rng, k))
        else:
            chosen.append(random_irregular(rng, k))
    return chosen


class Heap:
    """Objects dropped from DROP_HEIGHT_M over a disc at the origin and left to settle, or set
    down on the floor at ``placements`` ((x, y, yaw) each) when those are given."""

    def __init__(self, specs: Sequence[ObjectSpec], rng: np.random.Generator,
                 settle_s: float = 2.0,
                 placements: Sequence[tuple[float, float, float]] | None = None) -> None:
        self._client = p.connect(p.DIRECT)
        p.setGravity(0, 0, -9.81, physicsClientId=self._client)
        p.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP_S, numSolverIterations=50,
                                    deterministicOverlappingPairs=1,
                                    physicsClientId=self._client)
        self.floor = build_floor(self._client)
        self.spec_of: dict[int, ObjectSpec] = {}
        self.bodies: list[int] = []
        for n, spec in enumerate(specs):
            if placements is None:
                r = HEAP_RADIUS_M * np.sqrt(rng.random())
                a = rng.uniform(-np.pi, np.pi)
                x, y, z = r * np.cos(a), r * np.sin(a), DROP_HEIGHT_M + 0.04 * n
                yaw = float(rng.uniform(-np.pi, np.pi))
            else:
                (x, y, yaw), z = placements[n], 0.0
            body = spawn(self._client, spec, (x, y, z), yaw)
            self.bodies.append(body)
            self.spec_of[body] = spec
        for _ in range(round(settle_s / TIME_STEP_S)):
            p.stepSimulation(physicsClientId=self._client)
        self._drop_strays()

    def _drop_strays(self) -> None:
        """Remove objects that rolled far off the heap (out of every view)."""
        for body in list(self.bodies):
            x, y, _ = self.position(body)
            if np.hypot(x, y) > 0.45:
                p.removeBody(body, physicsClientId=self._client)
                self.bodies.remove(body)

    def position(self, body: int) -> np.ndarray:
        """Return a body's centre of mass (ground truth)."""
        return np.array(p.getBasePositionAndOrientation(body, physicsClientId=self._client)[0])

    def mass(self, body: int) -> float:
        """Return a body's mass (ground truth)."""
        return float(p.getDynamicsInfo(body, -1, physicsClientId=self._client)[0])

    def ray_hits(self, starts: np.ndarray, ends: np.ndarray) -> list[tuple]:
        """Return pybullet's first hit of each ray from ``starts`` to ``ends`` (M, 3 each):
        (body id or -1, link, hit fraction, hit position, hit normal), cast on one thread."""
        return p.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=1,
                              physicsClientId=self._client)

    def poses(self) -> list[tuple[ObjectSpec, tuple[float, ...], tuple[float, ...]]]:
        """Return (spec, centre of mass position, orientation) of every object still here."""
        out = []
        for body in self.bodies:
            position, orientation = p.getBasePositionAndOrientation(
                body, physicsClientId=self._client)
            out.append((self.spec_of[body], tuple(position), tuple(orientation)))
        return out

    def view(self, T_world_camera: np.ndarray, reality: Reality,
             k: Intrinsics = XTION) -> tuple[np.ndarray, np.ndarray]:
        """Return the depth image the sensor reports from ``T_world_camera`` (the reality's
        depth effects applied, drawing from the effects' own streams) and the mask of pixels
        on objects, as a segmentation of the frame would give it."""
        frame = render(self._client, k, T_world_camera, 0.0)
        on_object = np.isin(frame.segmentation, self.bodies)
        return reality.depth(frame.depth_m, k), on_object

    def picture(self, T_world_camera: np.ndarray, k: Intrinsics) -> np.ndarray:
        """Return the RGB image (H, W, 3) a perfect camera sees from ``T_world_camera``."""
        return render(self._client, k, T_world_camera, 0.0).rgb

    def close(self) -> None:
        """Disconnect the heap's client."""
        if p.isConnected(self._client):
            p.disconnect(self._client)

    def __enter__(self) -> Heap:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Return T_world_camera of an optical frame (z forward, y down in the image) at ``eye``
    looking at ``target``, the image's up as close to world +x as the view allows."""
    z = target - eye
    z = z / np.linalg.norm(z)
    up_hint = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(z, up_hint)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = eye
    return T


def camera_pose(rng: np.random.Generator, elevation_deg: tuple[float, float],
                distance_m: tuple[float, float], target_jitter_m: float = 0.05) -> np.ndarray:
    """Return a random camera pose looking at the heap: ``elevation_deg`` from vertical,
    ``distance_m`` from the target, from any side."""
    elevation = np.deg2rad(rng.uniform(*elevation_deg))
    azimuth = rng.uniform(-np.pi, np.pi)
    distance = rng.uniform(*distance_m)
    target = np.append(rng.uniform(-target_jitter_m, target_jitter_m, 2), 0.0)
    offset = distance * np.array([np.sin(elevation) * np.cos(azimuth),
                                  np.sin(elevation) * np.sin(azimuth), np.cos(elevation)])
    return look_at(target + offset, target)
