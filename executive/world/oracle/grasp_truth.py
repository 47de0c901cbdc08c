"""Ground-truth grasp labels: does a top-down parallel-jaw grasp hold, judged on the true
geometry of a heap (``heap.py``) with pybullet ray casts.

A grasp (x, y, z, theta) with the jaws open to ``opening`` is judged in four steps, each a
reason it can fail:

1. ``collision``: the open fingers (or the palm) meet something on the way down to z (more
   than 3 mm above the finger tips: lower edges are pushed aside);
2. ``miss``: closing, the jaws meet nothing, or close to under 3 mm (the executive reads that
   as empty jaws);
3. ``two_objects`` / ``off_pad`` / ``friction``: the jaws touch different bodies, or the object
   lies under a pad's edge only, not its centre line (a light object is turned out of the
   jaws), or a contact
   normal lies outside the friction cone of the jaw axis (the object squeezes out);
4. ``torque``: gravity's torque about the jaw axis exceeds what the pads resist (a long object
   gripped far from its centre of mass swings out).

The robust label of a grasp is its success rate over position perturbations (Gaussian, sigma
``perturb_m`` on x, y and z). Every ray of every grasp and perturbation goes to pybullet in one
batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...robot.hsr import FINGER_LENGTH_M, MAX_THROW_M, TCP_FROM_PALM_M
from .heap import Heap

FINGER_WIDTH_M = 0.025
FINGER_THICKNESS_M = 0.012
TIP_BELOW_TCP_M = FINGER_LENGTH_M - TCP_FROM_PALM_M
PALM_HALF_ACROSS_M = 0.03
CONTACT_FRICTION = 0.9
"""Object against pad: pybullet multiplies the pads' 1.5 by the objects' typical 0.6."""
TORQUE_CAPACITY_NM = 0.15
"""Torque about the jaw axis the two pads resist before the object swings."""
MIN_GRIP_M = 0.003
PUSH_ASIDE_M = 0.003
"""A finger tip coming down on an edge lower than this pushes it aside, not lands on it."""
CONTACT_BAND_M = 0.002
RAY_TOP_M = 0.6
BATCH = 8192
REASONS = ("ok", "collision", "miss", "two_objects", "off_pad", "friction", "torque")

_ACROSS = (-0.9, 0.0, 0.9)
_HEIGHTS_ABOVE_TIP_M = (0.002, 0.006, 0.015, 0.035)
_CENTRE_RAYS = np.array([c == 0.0 for _ in _HEIGHTS_ABOVE_TIP_M for c in _ACROSS])
"""Which closing rays run along a pad's centre line."""


@dataclass(frozen=True)
class Judgement:
    """Per grasp: success (bool), the reason code (index into REASONS), the body gripped
    (-1 for none)."""

    success: np.ndarray
    reason: np.ndarray
    body: np.ndarray


def _frames(grasps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the grasp centres (N, 3), jaw axes (N, 3) and across directions (N, 3)."""
    theta = grasps[:, 3]
    axis = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=-1)
    across = np.stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)], axis=-1)
    return grasps[:, :3], axis, across


def _descent_rays(centre, axis, across, opening):
    """Vertical rays down each finger's footprint to the tips, and down the palm's."""
    tip = centre[:, 2] - TIP_BELOW_TCP_M
    starts, ends = [], []
    for side in (1.0, -1.0):
        for along in (0.002, FINGER_THICKNESS_M - 0.002):
            for c in _ACROSS:
                xy = (centre + side * (opening / 2 + along) * axis
                      + c * FINGER_WIDTH_M / 2 * across)
                starts.append(np.column_stack([xy[:, :2], np.full(len(xy), RAY_TOP_M)]))
                ends.append(np.column_stack([xy[:, :2], tip + PUSH_ASIDE_M]))
    palm_bottom = centre[:, 2] + TCP_FROM_PALM_M
    for along in (-0.5, 0.0, 0.5):
        for c in (-1.0, 1.0):
            xy = centre + along * opening / 2 * axis + c * PALM_HALF_ACROSS_M * across
            starts.append(np.column_stack([xy[:, :2], np.full(len(xy), RAY_TOP_M)]))
            ends.append(np.column_stack([xy[:, :2], palm_bottom]))
    return np.stack(starts, 1), np.stack(ends, 1)


def _closing_rays(centre, axis, across, opening):
    """Horizontal rays along the jaw axis from each open pad's face to the other's."""
    tip = centre[:, 2] - TIP_BELOW_TCP_M
    starts, ends = [], []
    for h in _HEIGHTS_ABOVE_TIP_M:
        for c in _ACROSS:
            mid = centre + c * FINGER_WIDTH_M / 2 * across
            mid = np.column_stack([mid[:, :2], tip + h])
            starts.append(mid + opening / 2 * axis)
            ends.append(mid - opening / 2 * axis)
    return np.stack(starts, 1), np.stack(ends, 1)


def _cast(heap: Heap, starts: np.ndarray, ends: np.ndarray):
    """Return (body ids, hit fractions, hit normals) for rays (M, 3), in batches."""
    bodies, fractions, normals = [], [], []
    for k in range(0, len(starts), BATCH):
        hits = heap.ray_hits(starts[k:k + BATCH], ends[k:k + BATCH])
        bodies += [h[0] for h in hits]
        fractions += [h[2] for h in hits]
        normals += [h[4] for h in hits]
    return np.array(bodies), np.array(fractions), np.array(normals, dtype=float)


def as_executed(grasps: np.ndarray, floor_grasp_tcp_m: float) -> np.ndarray:
    """Return the grasps (N, 4) as the robot takes them: those planned with the grasp point
    below ``floor_grasp_tcp_m`` have their tips put down on the floor (z = 0)."""
    out = np.array(grasps, dtype=float).reshape(-1, 4)
    out[out[:, 2] < floor_grasp_tcp_m, 2] = TIP_BELOW_TCP_M
    return out


def judge(heap: Heap, grasps: np.ndarray, com_of: dict[int, np.ndarray],
          mass_of: dict[int, float], opening: float = MAX_THROW_M,
          floor_grasp_tcp_m: float = 0.0) -> Judgement:
    """Return the judgement of each grasp (N, 4 as x, y, z, theta) in ``heap``.

    ``com_of`` and ``mass_of`` give the graspable bodies' centres of mass and masses; hits on any
    other body (the floor) do not count as contacts. Grasps planned lower than
    ``floor_grasp_tcp_m`` are judged with their tips on the floor, as they are executed.
    """
    grasps = as_executed(grasps, floor_grasp_tcp_m)
    n = len(grasps)
    centre, axis, across = _frames(grasps)
    d_start, d_end = _descent_rays(centre, axis, across, opening)
    c_start, c_end = _closing_rays(centre, axis, across, opening)
    m_desc, m_close = d_start.shape[1], c_start.shape[1]
    starts = np.concatenate([d_start.reshape(-1, 3), c_start.reshape(-1, 3),
                             c_end.reshape(-1, 3)])
    ends = np.concatenate([d_end.reshape(-1, 3), c_end.reshape(-1, 3), c_start.reshape(-1, 3)])
    body, fraction, normal = _cast(heap, starts, ends)
    graspable = np.isin(body, list(com_of))
    split = [n * m_desc, n * (m_desc + m_close)]
    hit_down, hit_fwd, hit_back = np.split(graspable, split)
    collision = hit_down.reshape(n, m_desc).any(axis=1)

    def jaw(hit, frac, bod, nrm):
        hit, frac = hit.reshape(n, m_close), frac.reshape(n, m_close)
        bod, nrm = bod.reshape(n, m_close), nrm.reshape(n, m_close, 3)
        travel = np.where(hit, frac * opening, np.inf)
        stop = travel.min(axis=1)
        touching = hit & (travel <= stop[:, None] + CONTACT_BAND_M)
        first = np.where(touching, bod, -1).max(axis=1)
        mixed = (touching & (bod != first[:, None])).any(axis=1)
        # The object must lie under the pad's centre line, not only under its edge.
        centred = (hit & _CENTRE_RAYS & (bod == first[:, None])).any(axis=1)
        mean_normal = (nrm * touching[..., None]).sum(axis=1)
        mean_normal /= np.maximum(np.linalg.norm(mean_normal, axis=1, keepdims=True), 1e-9)
        return stop, first, mixed, centred, mean_normal

    f_body, b_body = np.split(body, split)[1:]
    f_frac, b_frac = np.split(fraction, split)[1:]
    f_norm, b_norm = np.split(normal, split)[1:]
    stop_p, body_p, mixed_p, centred_p, normal_p = jaw(hit_fwd, f_frac, f_body, f_norm)
    stop_m, body_m, mixed_m, centred_m, normal_m = jaw(hit_back, b_frac, b_body, b_norm)
    off_pad = ~(centred_p & centred_m)
    gap = opening - stop_p - stop_m
    miss = ~np.isfinite(stop_p) | ~np.isfinite(stop_m) | (gap < MIN_GRIP_M)
    two = mixed_p | mixed_m | (body_p != body_m)
    cos_cone = 1.0 / np.sqrt(1.0 + CONTACT_FRICTION**2)
    # The pad moving along -axis meets a surface whose normal points back along +axis.
    friction = ((np.einsum("ij,ij->i", normal_p, axis) < cos_cone)
                | (np.einsum("ij,ij->i", normal_m, -axis) < cos_cone))
    with np.errstate(invalid="ignore"):
        shift = np.where(miss, 0.0, (stop_m - stop_p) / 2)
    grip_mid = centre + shift[:, None] * axis
    torque = np.zeros(n, bool)
    for k in np.nonzero(~(collision | miss | two | off_pad))[0]:
        com = com_of[int(body_p[k])]
        lever = abs(float((com - grip_mid[k]) @ across[k]))
        torque[k] = mass_of[int(body_p[k])] * 9.81 * lever > TORQUE_CAPACITY_NM
    reason = np.select([collision, miss, two, off_pad, friction, torque],
                       [1, 2, 3, 4, 5, 6], default=0)
    return Judgement(reason == 0, reason, np.where(np.isin(reason, (0, 4, 5, 6)), body_p, -1))


def robust_quality(heap: Heap, grasps: np.ndarray, com_of: dict[int, np.ndarray],
                   mass_of: dict[int, float], rng: np.random.Generator, perturb_m: float,
                   samples: int = 10, opening: float = MAX_THROW_M,
                   floor_grasp_tcp_m: float = 0.0) -> np.ndarray:
    """Return each grasp's success rate (N,) over ``samples`` perturbations of its position
    (Gaussian, sigma ``perturb_m``); with ``perturb_m`` 0, the grasp itself, judged once.
    ``floor_grasp_tcp_m`` as for ``judge``."""
    grasps = np.asarray(grasps, dtype=float).reshape(-1, 4)
    if len(grasps) == 0:
        return np.zeros(0)
    if perturb_m <= 0:
        return judge(heap, grasps, com_of, mass_of, opening,
                     floor_grasp_tcp_m).success.astype(float)
    repeated = np.repeat(grasps, samples, axis=0)
    repeated[:, :3] += rng.normal(0.0, perturb_m, (len(repeated), 3))
    ok = judge(heap, repeated, com_of, mass_of, opening, floor_grasp_tcp_m).success
    return ok.reshape(len(grasps), samples).mean(axis=1)
