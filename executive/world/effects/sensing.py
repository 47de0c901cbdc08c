"""Effects on what the camera reports: depth noise, camera extrinsic error, head-tilt encoder
bias, lighting."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...robot.camera import Intrinsics
from .base import Effect, HeadState


class DepthNoise(Effect):
    """Per-pixel Gaussian depth noise that grows towards the image corners and with distance.

    sigma(r, z) = sigma_center + (sigma_corner - sigma_center) (r / r_corner)^radial_power
                  + per_metre max(z - reference_distance, 0), with r the pixel's distance to
    the principal point and r_corner that of the image corner: nearer than the reference
    distance the noise is the radial term alone. Source: Dex-Net MM Sect. IV-A
    (Xtion Pro Live on the HSR: ~2 mm at the centre, ~10 mm near the corners at ~0.95 m), and
    the growth of ~4 mm per metre it cites from Rauscher et al.
    """

    name = "depth_noise"
    prior = {
        "sigma_center_mm": (0.5, 5.0),
        "sigma_corner_mm": (2.0, 20.0),
        "per_metre_mm": (0.0, 8.0),
        "reference_distance_m": (0.5, 1.5),
        "radial_power": (0.5, 3.0),
    }
    defaults = {"sigma_center_mm": 2.0, "sigma_corner_mm": 10.0, "per_metre_mm": 4.0,
                "reference_distance_m": 0.95, "radial_power": 1.0}
    source = __doc__

    def sigma_m(self, depth_m: np.ndarray, k: Intrinsics) -> np.ndarray:
        """Return the noise standard deviation (metres) of every pixel of ``depth_m``."""
        v, u = np.mgrid[0 : depth_m.shape[0], 0 : depth_m.shape[1]]
        p = self.params
        r = np.hypot(u - k.cx, v - k.cy) / np.hypot(k.cx, k.cy)
        radial = r ** p["radial_power"]
        sigma_mm = (p["sigma_center_mm"] + (p["sigma_corner_mm"] - p["sigma_center_mm"]) * radial
                    + p["per_metre_mm"] * np.maximum(depth_m - p["reference_distance_m"], 0.0))
        return sigma_mm * 1e-3

    def on_depth(self, depth_m: np.ndarray, k: Intrinsics, rng: np.random.Generator) -> np.ndarray:
        noisy = depth_m + rng.standard_normal(depth_m.shape) * self.sigma_m(depth_m, k)
        return np.where(depth_m > 0, noisy, 0.0)


class CameraExtrinsicError(Effect):
    """A calibration error of the head camera: a fixed rotation and offset per episode.

    Source: hand-eye calibration of head cameras is typically good to a few tenths of a degree
    and a few mm; the prior spans up to 1 deg and 10 mm. The defaults (0.12 deg, 1.2 mm) are
    what the cylinder controller's 4.0 mm of Dex-Net MM Table I leaves room for.
    """

    name = "camera_extrinsic_error"
    prior = {"sigma_deg": (0.0, 1.0), "sigma_mm": (0.0, 10.0)}
    defaults = {"sigma_deg": 0.12, "sigma_mm": 1.2}
    source = __doc__

    def reset(self, rng: np.random.Generator) -> None:
        rotvec = np.deg2rad(self.params["sigma_deg"]) * rng.standard_normal(3)
        self._T_model_true = np.eye(4)
        self._T_model_true[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
        self._T_model_true[:3, 3] = 1e-3 * self.params["sigma_mm"] * rng.standard_normal(3)

    def on_camera_pose(self, T_world_camera: np.ndarray) -> np.ndarray:
        return T_world_camera @ self._T_model_true


class Lighting(Effect):
    """A change of lighting: exposure gain, colour cast and a moved light.

    Source: workshop lighting varies by window and time of day; gains of 0.6-1.4 and casts of a
    few percent are what auto-exposure leaves between sessions. The prior reaches beyond that
    (gain 0.4-1.6, cast to 0.2, the light 80 deg from overhead) so that the recognition bench's
    conditions past the classifier's training range (``executive bench recognition``) are
    realities a file can name too.
    """

    name = "lighting"
    prior = {"gain": (0.4, 1.6), "cast": (0.0, 0.2), "light_tilt_deg": (0.0, 80.0)}
    defaults = {"gain": 0.8, "cast": 0.04, "light_tilt_deg": 30.0}
    source = __doc__

    def reset(self, rng: np.random.Generator) -> None:
        self._cast = 1.0 + self.params["cast"] * rng.uniform(-1, 1, size=3)
        self._azimuth = rng.uniform(0, 2 * np.pi)

    def on_rgb(self, rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        scaled = rgb.astype(np.float32) * self.params["gain"] * self._cast
        return np.clip(scaled, 0, 255).astype(np.uint8)

    def light_direction(self, direction: np.ndarray) -> np.ndarray:
        tilt = np.deg2rad(self.params["light_tilt_deg"])
        lateral = np.array([np.cos(self._azimuth), np.sin(self._azimuth), 0.0])
        return np.cos(tilt) * np.asarray(direction) + np.sin(tilt) * lateral


class HeadTiltBias(Effect):
    """The head-tilt encoder reads off by a fixed angle: the camera looks a little higher or
    lower than the kinematics say, turned about the real tilt axis (not about the camera's own
    centre, as a calibration error would be).

    The bias is +/- ``bias_deg``, its sign drawn per episode. Source: the HSR's head encoders
    are zeroed by hand at start-up; a few tenths of a degree is common, a degree or two after a
    knock.
    """

    name = "head_tilt_bias"
    prior = {"bias_deg": (0.0, 2.0)}
    defaults = {"bias_deg": 0.5}
    source = __doc__

    def reset(self, rng: np.random.Generator) -> None:
        self._bias_rad = np.deg2rad(self.params["bias_deg"]) * float(rng.choice((-1.0, 1.0)))

    def on_camera(self, T_world_camera: np.ndarray, head: HeadState) -> np.ndarray:
        return head.tilted(T_world_camera, self._bias_rad)
