"""State estimation for the mobile base and for static objects, built on filterpy.

Two filters live here:

* :class:`BaseTracker` -- an Unscented Kalman filter over the omnidirectional base pose
  ``(x, y, yaw)`` in the world frame.  Odometry deltas (expressed in the base frame at the
  start of each step) drive the prediction; direct pose observations (for example from
  localisation against known landmarks) drive the update.  Yaw is kept in ``[-pi, pi)`` and
  every mean / residual / addition the UKF performs treats it as an angle.
* :class:`ObjectTracker` -- a linear Kalman filter over the 3D world position of a static
  object, with an optional random-walk drift in :meth:`ObjectTracker.predict`.

Units are metres and radians throughout.  Nothing here imports the rest of ``executive``.

filterpy notes (checked against the installed 2.0.0 source):

* ``UnscentedKalmanFilter.update`` reuses the sigma points left by the previous ``predict``
  (it never regenerates them) and applies the gain with ``state_add`` (``np.add`` unless
  given).  :class:`BaseTracker` therefore regenerates the sigma points from the current
  ``(x, P)`` before every update (so an update straight after construction, or two updates in
  a row, are correct) and passes an angle-wrapping ``state_add``.
* ``KalmanFilter`` keeps ``x`` as a ``(dim_x, 1)`` column; :class:`ObjectTracker` hides that
  and returns ``(3,)`` arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from filterpy.kalman import KalmanFilter, MerweScaledSigmaPoints, UnscentedKalmanFilter

from ..geometry import wrap_angle

__all__ = ["BaseTracker", "ObjectTracker"]

_YAW = 2  # index of yaw in the base state


def _vector(value: Sequence[float] | np.ndarray, size: int, name: str) -> np.ndarray:
    """Return ``value`` as a finite float array of shape ``(size,)``; ValueError otherwise."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a sequence of {size} numbers") from exc
    if arr.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr}")
    return arr


def _positive(value: float, name: str) -> float:
    """Return ``value`` as a float if it is finite and > 0; ValueError otherwise."""
    val = float(value)
    if not math.isfinite(val) or val <= 0.0:
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")
    return val


def _non_negative(value: float, name: str) -> float:
    """Return ``value`` as a float if it is finite and >= 0; ValueError otherwise."""
    val = float(value)
    if not math.isfinite(val) or val < 0.0:
        raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")
    return val


def _covariance3(value: np.ndarray | float, name: str) -> np.ndarray:
    """Return a 3x3 symmetric positive-definite covariance from a variance or a 3x3 matrix.

    A scalar is read as an isotropic variance (``value * I``).  Raises ValueError for any other
    shape, non-finite entries, an asymmetric matrix or one that is not positive definite.
    """
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a positive variance or a 3x3 matrix") from exc
    if arr.ndim == 0:
        return np.eye(3) * _positive(float(arr), name)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be a scalar variance or have shape (3, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    scale = max(float(np.max(np.abs(arr))), 1e-300)
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-9 * scale):
        raise ValueError(f"{name} must be symmetric")
    arr = 0.5 * (arr + arr.T)
    try:
        np.linalg.cholesky(arr)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"{name} must be positive definite") from exc
    return arr


# ---------------------------------------------------------------------------------------------
# UKF model functions for the base pose (pure functions: no state)


def _residual(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pose difference ``a - b`` with the yaw component wrapped to [-pi, pi)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d[_YAW] = wrap_angle(d[_YAW])
    return d


def _state_add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pose sum ``a + b`` (a correction added to a state) with the yaw wrapped."""
    s = np.asarray(a, dtype=float) + np.asarray(b, dtype=float)
    s[_YAW] = wrap_angle(s[_YAW])
    return s


def _pose_mean(sigmas: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted mean of pose sigma points: arithmetic for x, y and circular for yaw."""
    mean = np.empty(3)
    mean[:2] = weights @ sigmas[:, :2]
    yaws = sigmas[:, _YAW]
    sin_sum, cos_sum = float(weights @ np.sin(yaws)), float(weights @ np.cos(yaws))
    mean[_YAW] = wrap_angle(math.atan2(sin_sum, cos_sum))
    return mean


def _compose(state: np.ndarray, dt: float, delta: np.ndarray) -> np.ndarray:
    """Process model: apply the base-frame motion ``delta`` to the world pose ``state``.

    ``dt`` is required by filterpy's ``fx(x, dt, **fx_args)`` signature and is ignored.
    """
    del dt
    x, y, yaw = state
    dx, dy, dyaw = delta
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([x + c * dx - s * dy, y + s * dx + c * dy, wrap_angle(yaw + dyaw)])


def _observe_pose(state: np.ndarray) -> np.ndarray:
    """Measurement model for a direct pose observation: the pose itself (yaw wrapped)."""
    z = np.array(state, dtype=float)
    z[_YAW] = wrap_angle(z[_YAW])
    return z


class BaseTracker:
    """Unscented Kalman filter over the base pose ``(x, y, yaw)`` in the world frame.

    The process model composes an odometry delta ``(dx, dy, dyaw)``, expressed in the base
    frame at the start of the step, with the current pose.  Odometry noise is additive on that
    delta with standard deviations ``odom_trans_frac * hypot(dx, dy) + odom_floor_m`` on each
    of ``dx`` and ``dy`` and ``odom_rot_frac * |dyaw| + odom_floor_rad`` on ``dyaw``.  Pose
    observations are direct, with independent noise on x, y and yaw.

    Sigma points are Van der Merwe's scaled set with ``alpha=1, beta=2, kappa=0``, which gives
    non-negative weights (so the propagated covariance stays positive semi-definite).

    Args:
        pose: initial ``(x, y, yaw)`` in metres / radians; yaw is wrapped to ``[-pi, pi)``.
        sigma_xy_m: initial standard deviation of x and of y (metres, > 0).
        sigma_yaw_rad: initial standard deviation of yaw (radians, > 0).
        odom_trans_frac: translation noise per metre travelled (>= 0).
        odom_rot_frac: rotation noise per radian turned (>= 0).
        odom_floor_m: translation noise added to every step (metres, >= 0).
        odom_floor_rad: rotation noise added to every step (radians, >= 0).

    Raises:
        ValueError: ``pose`` is not 3 finite numbers, a sigma is not positive, or a noise
            fraction / floor is negative or not finite.
    """

    def __init__(
        self,
        pose: Sequence[float],
        *,
        sigma_xy_m: float = 0.01,
        sigma_yaw_rad: float = 0.01,
        odom_trans_frac: float = 0.02,
        odom_rot_frac: float = 0.02,
        odom_floor_m: float = 0.001,
        odom_floor_rad: float = 0.001,
    ) -> None:
        self._sigma_xy_m = _positive(sigma_xy_m, "sigma_xy_m")
        self._sigma_yaw_rad = _positive(sigma_yaw_rad, "sigma_yaw_rad")
        self._odom_trans_frac = _non_negative(odom_trans_frac, "odom_trans_frac")
        self._odom_rot_frac = _non_negative(odom_rot_frac, "odom_rot_frac")
        self._odom_floor_m = _non_negative(odom_floor_m, "odom_floor_m")
        self._odom_floor_rad = _non_negative(odom_floor_rad, "odom_floor_rad")
        points = MerweScaledSigmaPoints(3, alpha=1.0, beta=2.0, kappa=0.0, subtract=_residual)
        self._ukf = UnscentedKalmanFilter(
            dim_x=3,
            dim_z=3,
            dt=1.0,
            hx=_observe_pose,
            fx=_compose,
            points=points,
            x_mean_fn=_pose_mean,
            z_mean_fn=_pose_mean,
            residual_x=_residual,
            residual_z=_residual,
            state_add=_state_add,
        )
        self.reset(pose)

    def reset(
        self,
        pose: Sequence[float],
        sigma_xy_m: float | None = None,
        sigma_yaw_rad: float | None = None,
    ) -> None:
        """Restart the filter at ``pose`` with a diagonal covariance.

        The standard deviations default to the ones given at construction.  Returns nothing.

        Raises:
            ValueError: ``pose`` is not 3 finite numbers or a given sigma is not positive.
        """
        x = _vector(pose, 3, "pose")
        s_xy = self._sigma_xy_m if sigma_xy_m is None else _positive(sigma_xy_m, "sigma_xy_m")
        s_yaw = (
            self._sigma_yaw_rad
            if sigma_yaw_rad is None
            else _positive(sigma_yaw_rad, "sigma_yaw_rad")
        )
        x[_YAW] = wrap_angle(x[_YAW])
        self._ukf.x = x
        self._ukf.P = np.diag([s_xy**2, s_xy**2, s_yaw**2])
        self._ukf.x_prior = self._ukf.x.copy()
        self._ukf.P_prior = self._ukf.P.copy()
        self._ukf.x_post = self._ukf.x.copy()
        self._ukf.P_post = self._ukf.P.copy()

    def odometry_noise(self, delta_base: Sequence[float]) -> np.ndarray:
        """Return the 3x3 world-frame process noise covariance for one odometry step.

        The base-frame noise ``diag(s_t^2, s_t^2, s_r^2)`` is rotated into the world frame by
        the current yaw estimate.

        Raises:
            ValueError: ``delta_base`` is not 3 finite numbers.
        """
        delta = _vector(delta_base, 3, "delta_base")
        s_t = self._odom_trans_frac * math.hypot(delta[0], delta[1]) + self._odom_floor_m
        s_r = self._odom_rot_frac * abs(delta[2]) + self._odom_floor_rad
        yaw = float(self._ukf.x[_YAW])
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        q = rot @ np.diag([s_t**2, s_t**2, s_r**2]) @ rot.T
        return 0.5 * (q + q.T)

    def predict(self, delta_base: Sequence[float]) -> None:
        """Propagate the estimate through one odometry step.

        ``delta_base`` is ``(dx, dy, dyaw)`` in the base frame at the start of the step.  The
        covariance grows by :meth:`odometry_noise` plus the effect of the current uncertainty
        passing through the (nonlinear) composition.  Returns nothing.

        Raises:
            ValueError: ``delta_base`` is not 3 finite numbers.
            numpy.linalg.LinAlgError / scipy.linalg.LinAlgError: the covariance stopped being
                positive definite (should not happen with valid inputs).
        """
        delta = _vector(delta_base, 3, "delta_base")
        self._ukf.Q = self.odometry_noise(delta)
        self._ukf.predict(delta=delta)
        self._tidy()
        self._ukf.x_prior = self._ukf.x.copy()
        self._ukf.P_prior = self._ukf.P.copy()

    def update(
        self, observed_pose: Sequence[float], sigma_xy_m: float, sigma_yaw_rad: float
    ) -> None:
        """Fuse a direct observation of the pose ``(x, y, yaw)`` in the world frame.

        The observation noise is independent: ``sigma_xy_m`` on each of x and y,
        ``sigma_yaw_rad`` on yaw.  The yaw innovation is taken the short way round the circle.
        May be called any number of times between predictions.  Returns nothing.

        Raises:
            ValueError: ``observed_pose`` is not 3 finite numbers or a sigma is not positive.
        """
        z = _vector(observed_pose, 3, "observed_pose")
        s_xy = _positive(sigma_xy_m, "sigma_xy_m")
        s_yaw = _positive(sigma_yaw_rad, "sigma_yaw_rad")
        z[_YAW] = wrap_angle(z[_YAW])
        ukf = self._ukf
        # filterpy's update uses the sigma points left by the last predict(); regenerate them
        # from the current (x, P) so that updates before any predict, or back to back, are right.
        ukf.sigmas_f = ukf.points_fn.sigma_points(ukf.x, ukf.P)
        ukf.update(z, R=np.diag([s_xy**2, s_xy**2, s_yaw**2]))
        self._tidy()
        ukf.x_post = ukf.x.copy()
        ukf.P_post = ukf.P.copy()

    def _tidy(self) -> None:
        """Keep yaw wrapped and the covariance exactly symmetric after a filter step."""
        x = np.asarray(self._ukf.x, dtype=float).reshape(3)
        x[_YAW] = wrap_angle(x[_YAW])
        self._ukf.x = x
        p = np.asarray(self._ukf.P, dtype=float)
        self._ukf.P = 0.5 * (p + p.T)

    @property
    def pose(self) -> np.ndarray:
        """The pose estimate ``(x, y, yaw)`` as a new ``(3,)`` array, yaw in ``[-pi, pi)``."""
        return np.array(self._ukf.x, dtype=float).reshape(3)

    @property
    def covariance(self) -> np.ndarray:
        """The pose covariance as a new symmetric ``(3, 3)`` array (order x, y, yaw)."""
        return np.array(self._ukf.P, dtype=float)


class ObjectTracker:
    """Linear Kalman filter over the 3D world position of a static object.

    The state is the position itself (``F = H = I``).  :meth:`predict` adds optional
    random-walk noise for an object that may be nudged; :meth:`update` fuses position
    observations with their covariance.

    Args:
        position: initial ``(x, y, z)`` estimate in metres.
        covariance: initial covariance, a positive variance (``variance * I``) or a symmetric
            positive-definite 3x3 matrix.

    Raises:
        ValueError: ``position`` is not 3 finite numbers, or ``covariance`` is not a positive
            scalar / symmetric positive-definite 3x3 matrix.
    """

    def __init__(self, position: Sequence[float], covariance: np.ndarray | float) -> None:
        x = _vector(position, 3, "position")
        p = _covariance3(covariance, "covariance")
        self._kf = KalmanFilter(dim_x=3, dim_z=3)
        self._kf.F = np.eye(3)
        self._kf.H = np.eye(3)
        self._kf.Q = np.zeros((3, 3))
        self._kf.x = x.reshape(3, 1)
        self._kf.P = p

    def predict(self, drift_std_m: float = 0.0) -> None:
        """Advance one step: the position is unchanged, the covariance grows by
        ``drift_std_m**2 * I`` (random walk; zero leaves it unchanged).  Returns nothing.

        Raises:
            ValueError: ``drift_std_m`` is negative or not finite.
        """
        drift = _non_negative(drift_std_m, "drift_std_m")
        self._kf.predict(Q=np.eye(3) * drift**2)
        self._kf.P = 0.5 * (self._kf.P + self._kf.P.T)

    def update(self, observed_position: Sequence[float], covariance: np.ndarray | float) -> None:
        """Fuse an observed world position with its noise ``covariance`` (a positive variance
        or a symmetric positive-definite 3x3 matrix).  Returns nothing.

        Raises:
            ValueError: ``observed_position`` is not 3 finite numbers or ``covariance`` is
                invalid.
        """
        z = _vector(observed_position, 3, "observed_position")
        r = _covariance3(covariance, "covariance")
        self._kf.update(z.reshape(3, 1), R=r)
        self._kf.P = 0.5 * (self._kf.P + self._kf.P.T)

    @property
    def position(self) -> np.ndarray:
        """The position estimate as a new ``(3,)`` array in metres."""
        return np.array(self._kf.x, dtype=float).reshape(3)

    @property
    def covariance(self) -> np.ndarray:
        """The position covariance as a new symmetric ``(3, 3)`` array."""
        return np.array(self._kf.P, dtype=float)
