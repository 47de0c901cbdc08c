"""The grasp-quality CNN: a depth crop centred on and rotated to a grasp, plus the grasp's depth,
in; the probability that the grasp holds, out.

The layout follows the public Dex-Net 4.0 parallel-jaw network at a smaller input: the crop is a
96 x 96 pixel window (it spans the 135 mm throw at 1.2 m) resampled to 48 x 48, with the jaw
axis horizontal: 3.5 mm a pixel at 1 m, so an 8 mm rod is two pixels wide (at 32 x 32 it was
one and a half, too few for the network to tell across the rod from along it). Depths in the
crop are taken relative to the grasp depth, so the image stream sees shape and the pose stream
sees distance.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn

from ..classify import ModelFileError, read_model_file

WINDOW_PX = 96
CROP_PX = 48
RELATIVE_RANGE_M = 0.08
"""Crop depths are clipped to the grasp depth plus or minus this much."""
DEPTH_MEAN_M, DEPTH_SCALE_M = 1.0, 0.25


def crops(depth_m: np.ndarray, grasps_image: np.ndarray) -> np.ndarray:
    """Return one crop per image grasp (u, v, angle, depth): (N, CROP_PX, CROP_PX) float32 depths
    relative to the grasp depth, clipped to +-RELATIVE_RANGE_M, the jaw axis along the crop's
    rows and the grasp centre at the crop's centre."""
    out = np.empty((len(grasps_image), CROP_PX, CROP_PX), np.float32)
    scale = CROP_PX / WINDOW_PX
    centre = (CROP_PX - 1) / 2.0
    depth = depth_m.astype(np.float32)
    for n, (u, v, angle, d) in enumerate(grasps_image):
        # Rotate by -angle about (u, v), scale, then move (u, v) to the crop centre.
        M = cv2.getRotationMatrix2D((float(u), float(v)), float(np.rad2deg(angle)), scale)
        M[:, 2] += (centre - u, centre - v)
        crop = cv2.warpAffine(depth, M, (CROP_PX, CROP_PX), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REPLICATE)
        out[n] = np.clip(crop - d, -RELATIVE_RANGE_M, RELATIVE_RANGE_M)
    return out


def network_inputs(crop_stack: np.ndarray, depths_m: np.ndarray) -> tuple[torch.Tensor,
                                                                          torch.Tensor]:
    """Return the normalised (image, pose) tensors for crops (N, CROP_PX, CROP_PX) and
    depths (N,)."""
    image = torch.from_numpy(crop_stack / RELATIVE_RANGE_M).float().unsqueeze(1)
    pose = torch.from_numpy((np.asarray(depths_m) - DEPTH_MEAN_M) / DEPTH_SCALE_M).float()
    return image, pose.unsqueeze(1)


class GQCNN(nn.Module):
    """Image stream (conv 5x5x16 stride 2, 3x3x16, pool, 3x3x32, 3x3x32, pool, fc 128), pose
    stream (fc 16), merged (fc 128, fc 2). ``forward`` returns logits; ``quality`` the
    probability of success.

    Dex-Net 4.0 convolves its 96 x 96 input at full resolution; on the smaller crop a strided
    first convolution sees as far and scores four times as many crops a second on a CPU as a
    full-resolution one followed by pooling.
    """

    def __init__(self) -> None:
        super().__init__()
        self.image = nn.Sequential(
            nn.Conv2d(1, 16, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(16, 16, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(16, 32, 3, padding=1), nn.ReLU(),
            nn.Conv2d(32, 32, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Flatten(), nn.Linear(32 * (CROP_PX // 8) ** 2, 128), nn.ReLU())
        self.pose = nn.Sequential(nn.Linear(1, 16), nn.ReLU())
        self.merge = nn.Sequential(nn.Linear(128 + 16, 128), nn.ReLU(), nn.Linear(128, 2))

    def forward(self, image: torch.Tensor, pose: torch.Tensor) -> torch.Tensor:
        return self.merge(torch.cat([self.image(image), self.pose(pose)], dim=1))

    @torch.inference_mode()
    def quality(self, crop_stack: np.ndarray, depths_m: np.ndarray) -> np.ndarray:
        """Return the probability of success (N,) of each crop and grasp depth."""
        if len(crop_stack) == 0:
            return np.zeros(0)
        image, pose = network_inputs(crop_stack, depths_m)
        return torch.softmax(self(image, pose), dim=1)[:, 1].numpy().astype(np.float64)


@dataclass
class TrainedGQCNN:
    """A trained network and how it was made (policy, data, seed, held-out figures)."""

    network: GQCNN
    info: dict

    def save(self, path: Path) -> None:
        """Write the weights and the training record to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"format": "executive.gqcnn/1", "state": self.network.state_dict(),
                    "info": self.info}, path)

    @classmethod
    def load(cls, path: Path) -> TrainedGQCNN:
        """Read a network written by ``save``. Raises ModelFileError naming the file when it is
        missing, unreadable or not a GQ-CNN."""
        blob = read_model_file(path, "executive.gqcnn/1", "GQ-CNN", "executive grasp train")
        network = GQCNN()
        try:
            network.load_state_dict(blob["state"])
        except (RuntimeError, KeyError) as err:
            raise ModelFileError(f"{path}: weights do not fit the GQ-CNN ({err})") from None
        network.eval()
        return cls(network, dict(blob.get("info", {})))
