"""Behavioural tests for executive.world.tracker (BaseTracker UKF and ObjectTracker KF)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from executive.geometry import wrap_angle
from executive.robot.tracker import BaseTracker, ObjectTracker


def compose(pose: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Exact SE(2) composition of a world pose with a base-frame delta."""
    x, y, yaw = pose
    dx, dy, dyaw = delta
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([x + c * dx - s * dy, y + s * dx + c * dy, wrap_angle(yaw + dyaw)])


def angle_diff(a: float, b: float) -> float:
    return float(wrap_angle(a - b))


def pose_error(estimate: np.ndarray, truth: np.ndarray) -> np.ndarray:
    err = np.asarray(estimate, dtype=float) - np.asarray(truth, dtype=float)
    err[2] = wrap_angle(err[2])
    return err


def square_path() -> list[np.ndarray]:
    """A 1 m square driven forwards with in-place 90 degree turns, plus a sideways leg."""
    deltas: list[np.ndarray] = []
    for _ in range(4):
        deltas += [np.array([0.1, 0.0, 0.0])] * 10
        deltas += [np.array([0.0, 0.0, math.pi / 10])] * 5
    deltas += [np.array([0.0, 0.05, 0.0])] * 6  # omnidirectional strafe
    deltas += [np.array([0.05, -0.02, 0.1])] * 4  # combined motion
    return deltas


# ------------------------------------------------------------------------------------------
# dead reckoning


def test_dead_reckoning_square_path_ends_at_composed_pose() -> None:
    start = np.array([1.0, -2.0, 0.3])
    tracker = BaseTracker(start)
    truth = start.copy()
    dets = [np.linalg.det(tracker.covariance)]
    yaw_vars = [tracker.covariance[2, 2]]
    travelled = [0.0]
    for delta in square_path():
        tracker.predict(delta)
        truth = compose(truth, delta)
        dets.append(np.linalg.det(tracker.covariance))
        yaw_vars.append(tracker.covariance[2, 2])
        travelled.append(travelled[-1] + math.hypot(delta[0], delta[1]))
        np.testing.assert_allclose(tracker.covariance, tracker.covariance.T, atol=1e-15)
    est = tracker.pose
    np.testing.assert_allclose(est[:2], truth[:2], atol=2e-3)
    assert abs(angle_diff(est[2], truth[2])) < 1e-9
    # the square returns to the start (plus the final strafe/combined legs)
    expected_end = start
    for delta in square_path()[60:]:
        expected_end = compose(expected_end, delta)
    np.testing.assert_allclose(truth, expected_end, atol=1e-12)
    # without observations the uncertainty volume and the yaw variance only grow.  (The
    # marginal position variance may shrink while closing the loop: an early yaw error rotates
    # the path about its start, so its lever arm shrinks as the robot comes back.)
    assert all(b > a for a, b in zip(dets, dets[1:], strict=False))
    assert all(b > a for a, b in zip(yaw_vars, yaw_vars[1:], strict=False))
    # position uncertainty after the first 1 m leg is well above the start
    assert travelled[10] == pytest.approx(1.0)
    first_leg = BaseTracker(start)
    for delta in square_path()[:10]:
        first_leg.predict(delta)
    assert np.trace(first_leg.covariance[:2, :2]) > 1.5 * 2 * 0.01**2
    assert -math.pi <= est[2] < math.pi


def test_covariance_grows_more_for_more_motion() -> None:
    short = BaseTracker([0.0, 0.0, 0.0])
    long = BaseTracker([0.0, 0.0, 0.0])
    still = BaseTracker([0.0, 0.0, 0.0])
    spin = BaseTracker([0.0, 0.0, 0.0])
    for _ in range(20):
        short.predict([0.01, 0.0, 0.0])
        long.predict([0.1, 0.0, 0.0])
        still.predict([0.0, 0.0, 0.0])
        spin.predict([0.0, 0.0, 0.2])
    # more distance -> more position and more overall uncertainty
    assert np.trace(long.covariance[:2, :2]) > np.trace(short.covariance[:2, :2])
    assert np.linalg.det(long.covariance) > np.linalg.det(short.covariance)
    assert np.trace(short.covariance) > np.trace(still.covariance)
    # rotating in place grows yaw uncertainty beyond standing still
    assert spin.covariance[2, 2] > still.covariance[2, 2]
    # standing still only accumulates the floors: 0.01^2 + 20 * 0.001^2
    np.testing.assert_allclose(np.diag(still.covariance), [1e-4 + 20e-6] * 3, rtol=1e-9)
    # driving forward with yaw uncertainty makes lateral (y) error grow faster than x
    assert long.covariance[1, 1] > long.covariance[0, 0]


def test_odometry_noise_model() -> None:
    tracker = BaseTracker(
        [0.0, 0.0, 0.7],
        odom_trans_frac=0.1,
        odom_rot_frac=0.05,
        odom_floor_m=0.002,
        odom_floor_rad=0.003,
    )
    q = tracker.odometry_noise([0.3, 0.4, -0.2])
    s_t = 0.1 * 0.5 + 0.002
    s_r = 0.05 * 0.2 + 0.003
    np.testing.assert_allclose(q, np.diag([s_t**2, s_t**2, s_r**2]), atol=1e-15)


# ------------------------------------------------------------------------------------------
# observations


def test_pose_observation_pulls_in_proportion_to_uncertainty() -> None:
    prior_sigma = 0.1
    for obs_sigma in (0.1, 0.2, 0.05):
        tracker = BaseTracker([0.0, 0.0, 0.0], sigma_xy_m=prior_sigma, sigma_yaw_rad=prior_sigma)
        offset = np.array([0.3, -0.2, 0.1])
        before = tracker.covariance
        tracker.update(offset, sigma_xy_m=obs_sigma, sigma_yaw_rad=obs_sigma)
        gain = prior_sigma**2 / (prior_sigma**2 + obs_sigma**2)
        np.testing.assert_allclose(tracker.pose, gain * offset, atol=1e-9)
        post_var = prior_sigma**2 * obs_sigma**2 / (prior_sigma**2 + obs_sigma**2)
        np.testing.assert_allclose(tracker.covariance, np.eye(3) * post_var, atol=1e-12)
        assert np.all(np.diag(tracker.covariance) < np.diag(before))


def test_repeated_updates_without_predict_keep_shrinking() -> None:
    tracker = BaseTracker([0.0, 0.0, 0.0], sigma_xy_m=0.1, sigma_yaw_rad=0.1)
    for n in range(1, 6):
        tracker.update([0.1, 0.1, 0.1], sigma_xy_m=0.1, sigma_yaw_rad=0.1)
        # information adds up: 1/P = (1 + n) / 0.01
        np.testing.assert_allclose(np.diag(tracker.covariance), [0.01 / (1 + n)] * 3, rtol=1e-9)
        np.testing.assert_allclose(tracker.pose, [0.1 * n / (1 + n)] * 3, atol=1e-9)


def test_anisotropic_observation_weights_axes_separately() -> None:
    tracker = BaseTracker([0.0, 0.0, 0.0], sigma_xy_m=0.05, sigma_yaw_rad=0.5)
    tracker.update([0.1, 0.1, 0.4], sigma_xy_m=0.5, sigma_yaw_rad=0.05)
    est = tracker.pose
    # confident prior position barely moves; uncertain prior yaw jumps to the observation
    assert abs(est[0]) < 0.002 and abs(est[1]) < 0.002
    assert abs(est[2] - 0.4) < 0.01


def test_noisy_odometry_with_observations_beats_dead_reckoning_and_is_consistent() -> None:
    rng = np.random.default_rng(1234)
    params = dict(
        sigma_xy_m=0.02,
        sigma_yaw_rad=0.02,
        odom_trans_frac=0.05,
        odom_rot_frac=0.05,
        odom_floor_m=0.002,
        odom_floor_rad=0.002,
    )
    obs_sigma_xy, obs_sigma_yaw = 0.05, 0.03
    n_runs, n_steps, obs_every = 8, 200, 10

    dr_errors: list[float] = []
    kf_errors: list[float] = []
    nees: list[float] = []
    within_3_sigma = 0
    checked = 0
    for _ in range(n_runs):
        truth = np.array([0.0, 0.0, math.pi - 0.5])
        start_noise = rng.normal(0.0, [0.02, 0.02, 0.02])
        start = truth + start_noise
        dead = BaseTracker(start, **params)
        filt = BaseTracker(start, **params)
        for k in range(n_steps):
            true_delta = np.array([0.05, 0.01 * math.sin(k / 15), 0.04 * math.cos(k / 25)])
            truth = compose(truth, true_delta)
            q = filt.odometry_noise(true_delta)
            std = np.sqrt([q[0, 0], q[0, 0], q[2, 2]])  # isotropic translation noise
            odom = true_delta + rng.normal(0.0, std)
            dead.predict(odom)
            filt.predict(odom)
            if (k + 1) % obs_every == 0:
                obs = truth + rng.normal(0.0, [obs_sigma_xy, obs_sigma_xy, obs_sigma_yaw])
                obs[2] = wrap_angle(obs[2])
                filt.update(obs, obs_sigma_xy, obs_sigma_yaw)
            e_dr = pose_error(dead.pose, truth)
            e_kf = pose_error(filt.pose, truth)
            dr_errors.append(float(np.hypot(e_dr[0], e_dr[1])))
            kf_errors.append(float(np.hypot(e_kf[0], e_kf[1])))
            cov = filt.covariance
            nees.append(float(e_kf @ np.linalg.solve(cov, e_kf)))
            within_3_sigma += int(np.all(np.abs(e_kf) <= 3.0 * np.sqrt(np.diag(cov))))
            checked += 1
            assert -math.pi <= filt.pose[2] < math.pi

    dr_final = np.mean(dr_errors[n_steps - 1 :: n_steps])
    kf_final = np.mean(kf_errors[n_steps - 1 :: n_steps])
    assert np.mean(kf_errors) < 0.6 * np.mean(dr_errors)
    assert kf_final < dr_final
    # NEES of a consistent 3-state filter averages 3
    assert 1.5 < np.mean(nees) < 5.0, np.mean(nees)
    assert within_3_sigma / checked > 0.95


# ------------------------------------------------------------------------------------------
# yaw wrapping


def test_turning_through_pi_tracks_yaw_across_the_wrap() -> None:
    tracker = BaseTracker([0.0, 0.0, math.pi - 0.3], sigma_yaw_rad=0.05)
    truth = np.array([0.0, 0.0, math.pi - 0.3])
    yaws = []
    for _ in range(6):
        delta = np.array([0.05, 0.0, 0.1])
        tracker.predict(delta)
        truth = compose(truth, delta)
        yaws.append(tracker.pose[2])
        assert abs(angle_diff(tracker.pose[2], truth[2])) < 1e-9
        assert tracker.covariance[2, 2] < 0.01  # no blow-up at the wrap
    assert yaws[-1] < 0.0 < yaws[0]  # it really crossed
    assert all(abs(y) > 2.5 for y in yaws)  # never averaged to ~0
    np.testing.assert_allclose(tracker.pose[:2], truth[:2], atol=1e-3)


def test_uncertain_yaw_at_pi_keeps_mean_and_variance() -> None:
    sigma = 0.3
    tracker = BaseTracker([0.0, 0.0, math.pi], sigma_yaw_rad=sigma, odom_floor_rad=0.0)
    tracker.predict([0.0, 0.0, 0.0])
    assert abs(angle_diff(tracker.pose[2], math.pi)) < 1e-9
    assert tracker.pose[2] < 0.0  # [-pi, pi): -pi, not pi
    np.testing.assert_allclose(tracker.covariance[2, 2], sigma**2, rtol=1e-9)


def test_observation_across_the_wrap_goes_the_short_way() -> None:
    tracker = BaseTracker([0.0, 0.0, math.pi - 0.05], sigma_yaw_rad=0.1)
    tracker.update([0.0, 0.0, -math.pi + 0.05], sigma_xy_m=0.01, sigma_yaw_rad=0.1)
    yaw = tracker.pose[2]
    assert abs(angle_diff(yaw, math.pi)) < 1e-9
    assert abs(yaw) > 3.0
    np.testing.assert_allclose(tracker.covariance[2, 2], 0.005, rtol=1e-9)


def test_reset_restarts_filter() -> None:
    tracker = BaseTracker([0.0, 0.0, 0.0], sigma_xy_m=0.02)
    for _ in range(10):
        tracker.predict([0.1, 0.0, 0.1])
    tracker.reset([1.0, 2.0, 4.0])
    np.testing.assert_allclose(tracker.pose, [1.0, 2.0, 4.0 - 2 * math.pi])
    np.testing.assert_allclose(tracker.covariance, np.diag([4e-4, 4e-4, 1e-4]))
    tracker.reset([0.0, 0.0, 0.0], sigma_xy_m=1.0, sigma_yaw_rad=0.5)
    np.testing.assert_allclose(tracker.covariance, np.diag([1.0, 1.0, 0.25]))


def test_wrap_angle_interval() -> None:
    assert wrap_angle(math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(-math.pi)
    assert isinstance(wrap_angle(1.0), float)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(wrap_angle(np.array([0.0, 7.0])), [0.0, 7.0 - 2 * math.pi])


# ------------------------------------------------------------------------------------------
# ObjectTracker


def test_object_tracker_converges_with_covariance_shrinking_as_one_over_n() -> None:
    rng = np.random.default_rng(7)
    true_pos = np.array([1.2, -0.4, 0.75])
    prior_var = 1.0
    obs_var = 0.02**2
    tracker = ObjectTracker(true_pos + np.array([0.3, -0.2, 0.1]), prior_var)
    for n in range(1, 201):
        tracker.update(true_pos + rng.normal(0.0, math.sqrt(obs_var), 3), obs_var)
        expected_var = 1.0 / (1.0 / prior_var + n / obs_var)
        np.testing.assert_allclose(tracker.covariance, np.eye(3) * expected_var, rtol=1e-6)
        if n in (10, 50, 200):
            np.testing.assert_allclose(tracker.covariance[0, 0] * n / obs_var, 1.0, rtol=0.01)
    err = np.abs(tracker.position - true_pos)
    assert np.all(err < 4.0 * math.sqrt(obs_var / 200))


def test_object_tracker_full_covariance_and_drift() -> None:
    prior = np.diag([0.04, 0.01, 0.09])
    tracker = ObjectTracker([0.0, 0.0, 0.0], prior)
    r = np.array([[0.04, 0.01, 0.0], [0.01, 0.04, 0.0], [0.0, 0.0, 0.01]])
    tracker.update([0.1, 0.1, 0.1], r)
    # compare with the closed-form linear update
    k = prior @ np.linalg.inv(prior + r)
    np.testing.assert_allclose(tracker.position, k @ np.array([0.1, 0.1, 0.1]), atol=1e-12)
    post = (np.eye(3) - k) @ prior
    np.testing.assert_allclose(tracker.covariance, post, atol=1e-12)
    # predict without drift changes nothing, with drift adds drift^2 * I
    tracker.predict()
    np.testing.assert_allclose(tracker.covariance, post, atol=1e-12)
    tracker.predict(drift_std_m=0.01)
    np.testing.assert_allclose(tracker.covariance, post + np.eye(3) * 1e-4, atol=1e-12)
    np.testing.assert_allclose(tracker.position, k @ np.array([0.1, 0.1, 0.1]), atol=1e-12)
    assert tracker.position.shape == (3,)


# ------------------------------------------------------------------------------------------
# input validation


@pytest.mark.parametrize(
    "call",
    [
        lambda: BaseTracker([0.0, 0.0]),
        lambda: BaseTracker([[0.0, 0.0, 0.0]]),
        lambda: BaseTracker([0.0, 0.0, float("nan")]),
        lambda: BaseTracker([0.0, 0.0, 0.0], sigma_xy_m=0.0),
        lambda: BaseTracker([0.0, 0.0, 0.0], sigma_yaw_rad=-1.0),
        lambda: BaseTracker([0.0, 0.0, 0.0], odom_trans_frac=-0.1),
        lambda: BaseTracker([0.0, 0.0, 0.0], odom_floor_rad=float("inf")),
        lambda: BaseTracker([0.0, 0.0, 0.0]).predict([0.1, 0.0]),
        lambda: BaseTracker([0.0, 0.0, 0.0]).predict("abc"),
        lambda: BaseTracker([0.0, 0.0, 0.0]).update([0.0, 0.0, 0.0, 0.0], 0.1, 0.1),
        lambda: BaseTracker([0.0, 0.0, 0.0]).update([0.0, 0.0, 0.0], 0.0, 0.1),
        lambda: BaseTracker([0.0, 0.0, 0.0]).update([0.0, 0.0, 0.0], 0.1, -0.1),
        lambda: BaseTracker([0.0, 0.0, 0.0]).reset([0.0]),
        lambda: ObjectTracker([0.0, 0.0], 1.0),
        lambda: ObjectTracker([0.0, 0.0, 0.0], 0.0),
        lambda: ObjectTracker([0.0, 0.0, 0.0], -1.0),
        lambda: ObjectTracker([0.0, 0.0, 0.0], np.eye(2)),
        lambda: ObjectTracker(
            [0.0, 0.0, 0.0], np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        ),
        lambda: ObjectTracker([0.0, 0.0, 0.0], np.diag([1.0, -1.0, 1.0])),
        lambda: ObjectTracker([0.0, 0.0, 0.0], 1.0).update([0.0, 0.0], 1.0),
        lambda: ObjectTracker([0.0, 0.0, 0.0], 1.0).update([0.0, 0.0, 0.0], np.ones(3)),
        lambda: ObjectTracker([0.0, 0.0, 0.0], 1.0).predict(-0.1),
    ],
)
def test_bad_inputs_raise_value_error(call) -> None:
    with pytest.raises(ValueError):
        call()
