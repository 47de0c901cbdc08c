"""The grasp-crop VAE: a 4 x 100 x 100 RGB-D crop compressed to a latent of ~24 numbers.

Colour and depth go through two parallel streams (a 2 x 2 average, then three stride-2
convolutions: 100 -> 50 -> 25 -> 13 -> 7 pixels), so that neither leaks into the other's
features; the two feature maps meet in one fully connected layer that gives the latent's mean
and log-variance. The decoder mirrors this: one fully connected layer, then a stream per
modality of upsampling and convolutions back to 50 x 50, and a bilinear doubling to 100 x 100.
The first averaging is what keeps training on two CPU cores within minutes: a crop spans
0.20 m, so after it a pixel is 4 mm and the thinnest handle (12 mm) is still three wide.

The VAE-ic variant adds a classification head on the latent mean that tells a crop from the
same crop turned by a quarter turn (the turned one stands for a grasp across the wrong axis).
Its loss is ``alpha * reconstruction + beta * classification``; the plain VAE is alpha 1,
beta 0. The reconstruction term is the squared error of each channel after scaling it by the
training set's mean and spread (so colour and depth weigh alike), plus a small KL term.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from ..classify import ModelFileError, read_model_file

CROP_SHAPE = (4, 100, 100)
"""A crop: R, G, B, depth; 100 x 100 pixels, the grasp axis along the rows."""
LATENT_DIM = 24
WIDTHS = (16, 32, 32)
"""Channels of each stream's three convolutions."""
BOTTLENECK_PX = 7
KL_WEIGHT = 1e-3
"""The KL term's weight against the per-pixel reconstruction error (a mean over pixels)."""
LOGVAR_START = -4.0
"""The latent log-variance the encoder starts from."""
FORMAT = "executive.preference_vae/1"
VAE_PATH = Path(__file__).resolve().parent.parent.parent / "models" / "preference_vae.pt"
"""The committed weights."""


def _stream(channels: int) -> nn.Sequential:
    """Return one encoder stream: ``channels`` x 100 x 100 in, WIDTHS[-1] x 7 x 7 out."""
    a, b, c = WIDTHS
    return nn.Sequential(
        nn.AvgPool2d(2),  # 50
        nn.Conv2d(channels, a, 4, 2, 1), nn.LeakyReLU(0.1),  # 25
        nn.Conv2d(a, b, 3, 2, 1), nn.LeakyReLU(0.1),  # 13
        nn.Conv2d(b, c, 3, 2, 1), nn.LeakyReLU(0.1),  # 7
        nn.Flatten())


def _unstream(channels: int) -> nn.Sequential:
    """Return one decoder stream: WIDTHS[-1] x 7 x 7 in, ``channels`` x 100 x 100 out
    (upsampling then a convolution at each step: no checkerboard of transposed ones)."""
    a, b, c = WIDTHS
    return nn.Sequential(
        nn.Upsample(size=13, mode="nearest"), nn.Conv2d(c, b, 3, 1, 1), nn.LeakyReLU(0.1),
        nn.Upsample(size=25, mode="nearest"), nn.Conv2d(b, a, 3, 1, 1), nn.LeakyReLU(0.1),
        nn.Upsample(size=50, mode="nearest"), nn.Conv2d(a, channels, 3, 1, 1),
        nn.Upsample(scale_factor=2, mode="bilinear", align_corners=False))  # 100


class CropVAE(nn.Module):
    """The two-stream VAE with an optional quarter-turn classification head (VAE-ic).

    ``mean`` and ``std`` (4,) scale the input channels; ``forward`` returns the scaled
    reconstruction, the latent mean and log-variance, and the head's logit (one per crop).
    """

    def __init__(self, latent_dim: int = LATENT_DIM) -> None:
        super().__init__()
        self.latent_dim = latent_dim
        flat = WIDTHS[-1] * BOTTLENECK_PX * BOTTLENECK_PX
        self.rgb_in, self.depth_in = _stream(3), _stream(1)
        self.to_latent = nn.Linear(2 * flat, 2 * latent_dim)
        with torch.no_grad():  # a narrow posterior at first: the decoder can read z at once
            self.to_latent.bias[latent_dim:].fill_(LOGVAR_START)
        self.from_latent = nn.Sequential(nn.Linear(latent_dim, 2 * flat), nn.LeakyReLU(0.1))
        self.rgb_out, self.depth_out = _unstream(3), _unstream(1)
        self.turned = nn.Sequential(nn.Linear(latent_dim, 32), nn.ReLU(), nn.Linear(32, 1))
        self.register_buffer("mean", torch.zeros(4))
        self.register_buffer("std", torch.ones(4))

    def scale(self, crops: torch.Tensor) -> torch.Tensor:
        """Return ``crops`` (N, 4, 100, 100) with each channel scaled by ``mean`` and ``std``."""
        return (crops - self.mean.view(1, 4, 1, 1)) / self.std.view(1, 4, 1, 1)

    def encode_scaled(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the latent mean and log-variance (N, latent) of scaled crops ``x``."""
        h = torch.cat([self.rgb_in(x[:, :3]), self.depth_in(x[:, 3:])], dim=1)
        mu, logvar = self.to_latent(h).chunk(2, dim=1)
        return mu, logvar.clamp(-10.0, 10.0)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        """Return the scaled reconstruction (N, 4, 100, 100) of latents ``z``."""
        h = self.from_latent(z)
        rgb, depth = h.chunk(2, dim=1)
        shape = (-1, WIDTHS[-1], BOTTLENECK_PX, BOTTLENECK_PX)
        return torch.cat([self.rgb_out(rgb.reshape(shape)),
                          self.depth_out(depth.reshape(shape))], dim=1)

    def forward(self, x: torch.Tensor, sample: bool = True
                ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Return (reconstruction, mu, logvar, turned logit) of scaled crops ``x``; ``sample``
        draws z from the posterior (training), else decodes the mean."""
        mu, logvar = self.encode_scaled(x)
        z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar) if sample else mu
        return self.decode(z), mu, logvar, self.turned(mu).squeeze(1)


@dataclass(frozen=True)
class LossWeights:
    """``alpha`` weighs the reconstruction (with its KL term), ``beta`` the quarter-turn
    classification. The plain VAE is (1, 0)."""

    alpha: float = 1.0
    beta: float = 0.0


def vae_loss(model: CropVAE, x: torch.Tensor, turned: torch.Tensor,
             weights: LossWeights = LossWeights()) -> dict[str, torch.Tensor]:
    """Return the loss terms on a batch of scaled crops ``x`` whose ``turned`` (N,) flags say
    which are quarter-turned: ``reconstruction`` (mean squared error per pixel), ``kl``,
    ``classification`` (binary cross-entropy of the head), and ``total`` =
    alpha * (reconstruction + KL_WEIGHT * kl) + beta * classification."""
    recon, mu, logvar, logit = model(x)
    rec = F.mse_loss(recon, x)
    kl = -0.5 * torch.mean(torch.sum(1 + logvar - mu.pow(2) - logvar.exp(), dim=1))
    cls = F.binary_cross_entropy_with_logits(logit, turned.float())
    total = weights.alpha * (rec + KL_WEIGHT * kl) + weights.beta * cls
    return {"total": total, "reconstruction": rec, "kl": kl, "classification": cls}


@dataclass
class TrainedVAE:
    """A trained crop VAE and its record (the command that made it, the data, the losses).

    ``latent_mean`` and ``latent_std`` (latent,) are the spread of the training crops'
    latents: the GPs standardise latents with them.
    """

    network: CropVAE
    info: dict = field(default_factory=dict)
    latent_mean: np.ndarray | None = None
    latent_std: np.ndarray | None = None

    @property
    def latent_dim(self) -> int:
        """Return the latent's size."""
        return self.network.latent_dim

    def encode(self, crops: np.ndarray, batch: int = 256) -> np.ndarray:
        """Return the latent means (N, latent) float64 of ``crops`` (N, 4, 100, 100), any
        float dtype. Raises ValueError for crops of another shape."""
        crops = np.asarray(crops)
        if crops.ndim != 4 or crops.shape[1:] != CROP_SHAPE:
            raise ValueError(f"crops must be (N, 4, 100, 100), not {crops.shape}")
        out = np.empty((len(crops), self.latent_dim))
        self.network.eval()
        with torch.no_grad():
            for i in range(0, len(crops), batch):
                x = self.network.scale(torch.from_numpy(crops[i:i + batch].astype(np.float32)))
                out[i:i + batch] = self.network.encode_scaled(x)[0].numpy()
        return out

    def reconstruct(self, crops: np.ndarray) -> np.ndarray:
        """Return the reconstruction of ``crops`` (N, 4, 100, 100) from their latent means, in
        the crops' own units (float32)."""
        self.network.eval()
        with torch.no_grad():
            x = self.network.scale(torch.from_numpy(np.asarray(crops, np.float32)))
            recon = self.network(x, sample=False)[0]
            recon = recon * self.network.std.view(1, 4, 1, 1) + self.network.mean.view(1, 4, 1, 1)
        return recon.numpy()

    def standardise(self, latents: np.ndarray) -> np.ndarray:
        """Return ``latents`` scaled by the training latents' mean and spread (unchanged when
        the VAE has none)."""
        if self.latent_mean is None or self.latent_std is None:
            return np.asarray(latents, np.float64)
        return (np.asarray(latents) - self.latent_mean) / self.latent_std

    def save(self, path: Path) -> None:
        """Write the weights, the latent spread and the record to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        spread = None if self.latent_mean is None else {
            "mean": torch.from_numpy(np.asarray(self.latent_mean, np.float32)),
            "std": torch.from_numpy(np.asarray(self.latent_std, np.float32))}
        torch.save({"format": FORMAT, "latent_dim": self.latent_dim,
                    "state": self.network.state_dict(), "latents": spread, "info": self.info},
                   path)

    @classmethod
    def load(cls, path: Path = VAE_PATH) -> TrainedVAE:
        """Read a VAE written by ``save``. Raises ModelFileError naming the file when it is
        missing, unreadable or not a crop VAE."""
        path = Path(path)
        blob = read_model_file(path, FORMAT, "preference VAE", "executive train vae")
        network = CropVAE(int(blob.get("latent_dim", LATENT_DIM)))
        try:
            network.load_state_dict(blob["state"])
        except (RuntimeError, KeyError) as err:
            raise ModelFileError(f"{path}: weights do not fit the crop VAE ({err})") from None
        network.eval()
        spread = blob.get("latents")
        mean = None if spread is None else spread["mean"].double().numpy()
        std = None if spread is None else spread["std"].double().numpy()
        return cls(network, dict(blob.get("info", {})), mean, std)
