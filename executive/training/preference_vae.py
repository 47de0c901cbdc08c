"""Fitting the grasp-crop VAE (and its VAE-ic variant) on simulated grasp crops.

Each batch of crops is augmented with quarter turns: a crop turned by 0 or 180 degrees is the
same grasp (the jaws are symmetric), one turned by 90 or 270 degrees is the grasp across the
other axis, the VAE-ic head's negative. Half of every batch is turned each way, so the VAE
reconstructs both and the head (weighted by beta) learns to tell them apart. A share of the
crops is held out to report the reconstruction error against the mean image's.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
import torch

from ..skills.preference.vae import LATENT_DIM, CropVAE, LossWeights, TrainedVAE, vae_loss


@dataclass(frozen=True)
class VaeSettings:
    """How to fit: latent size, loss weights, epochs (each over every training crop once),
    batch size, learning rate, the held-out share, the torch thread count and a time limit
    after which training stops at the end of a batch."""

    latent_dim: int = LATENT_DIM
    alpha: float = 1.0
    beta: float = 0.0
    epochs: int = 10
    batch: int = 64
    learning_rate: float = 2e-3
    held_out: float = 0.05
    threads: int = 2
    max_minutes: float = 14.0


def _augment(x: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Return the batch with each crop turned by k quarter turns (k random) and whether k is
    odd (the crop now shows the grasp across the other axis)."""
    turns = rng.integers(0, 4, len(x))
    out = np.stack([np.rot90(c, k=int(k), axes=(-2, -1)) for c, k in zip(x, turns, strict=True)])
    return np.ascontiguousarray(out), turns % 2 == 1


def _channel_spread(crops: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sample = crops[:: max(1, len(crops) // 2000)].astype(np.float32)
    mean = sample.mean(axis=(0, 2, 3))
    std = sample.std(axis=(0, 2, 3)) + 1e-3
    return mean, std


def evaluate(vae: TrainedVAE, crops: np.ndarray, seed: int = 0) -> dict:
    """Return the held-out figures of ``vae`` on ``crops``: the reconstruction's mean squared
    error per pixel in scaled units, the mean image's (the same crops' own mean), and the
    quarter-turn head's accuracy on the crops turned at random."""
    rng = np.random.default_rng(seed)
    x, turned = _augment(crops.astype(np.float32), rng)
    net = vae.network
    net.eval()
    with torch.no_grad():
        scaled = net.scale(torch.from_numpy(x))
        recon, mu, _, logit = net(scaled, sample=False)
        mse = float(torch.mean((recon - scaled) ** 2))
        mean_image = float(torch.mean((scaled - scaled.mean(dim=0, keepdim=True)) ** 2))
        head = float(((logit > 0).numpy() == turned).mean())
    return {"reconstruction_mse": mse, "mean_image_mse": mean_image,
            "turn_head_accuracy": head}


def train_vae(crops: np.ndarray, settings: VaeSettings = VaeSettings(), seed: int = 0,
              log: object = None) -> TrainedVAE:
    """Return a VAE fitted on ``crops`` (N, 4, 100, 100), its ``info`` holding the settings,
    the crop count, the wall time, each epoch's mean loss and the held-out figures
    (``evaluate``). ``log``, if given, is called with a line after each epoch. Raises
    ValueError for fewer than 20 crops or crops of another shape."""
    crops = np.asarray(crops)
    if crops.ndim != 4 or crops.shape[1:] != (4, 100, 100) or len(crops) < 20:
        raise ValueError(f"need 20 crops or more of (4, 100, 100), got {crops.shape}")
    torch.set_num_threads(settings.threads)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(crops))
    n_test = max(2, int(settings.held_out * len(crops)))
    test, train = crops[order[:n_test]], crops[order[n_test:]]
    net = CropVAE(settings.latent_dim)
    mean, std = _channel_spread(train)
    net.mean.copy_(torch.from_numpy(mean))
    net.std.copy_(torch.from_numpy(std))
    optimiser = torch.optim.Adam(net.parameters(), lr=settings.learning_rate)
    steps = settings.epochs * max(1, len(train) // settings.batch)
    # A short warm-up, then a cosine decay to a small share of the rate.
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, settings.learning_rate,
                                                   total_steps=steps, pct_start=0.1,
                                                   div_factor=10.0)
    weights = LossWeights(settings.alpha, settings.beta)
    start, history, stopped, done = time.perf_counter(), [], False, 0
    for epoch in range(settings.epochs):
        net.train()
        perm = rng.permutation(len(train))
        totals = np.zeros(4)
        batches = 0
        for i in range(0, len(perm) - settings.batch + 1, settings.batch):
            x, turned = _augment(train[perm[i:i + settings.batch]].astype(np.float32), rng)
            terms = vae_loss(net, net.scale(torch.from_numpy(x)), torch.from_numpy(turned),
                             weights)
            optimiser.zero_grad()
            terms["total"].backward()
            optimiser.step()
            if done < steps - 1:
                schedule.step()
            done += 1
            totals += [float(terms[k].detach()) for k in ("total", "reconstruction", "kl",
                                                  "classification")]
            batches += 1
            if time.perf_counter() - start > 60 * settings.max_minutes:
                stopped = True
                break
        row = dict(zip(("total", "reconstruction", "kl", "classification"),
                       (totals / max(batches, 1)).round(5).tolist(), strict=True))
        history.append({"epoch": epoch + 1, **row})
        if callable(log):
            log(f"epoch {epoch + 1}: {row} ({time.perf_counter() - start:.0f} s)")
        if stopped:
            break
    wall = time.perf_counter() - start
    vae = TrainedVAE(net)
    latents = vae.encode(train[:: max(1, len(train) // 4000)])
    vae.latent_mean, vae.latent_std = latents.mean(axis=0), latents.std(axis=0) + 1e-6
    vae.info = {"settings": asdict(settings), "seed": seed, "crops": int(len(crops)),
                "train_crops": int(len(train)), "held_out_crops": int(n_test),
                "train_s": round(wall, 1), "stopped_by_time": stopped,
                "torch_threads": settings.threads, "history": history,
                "held_out": evaluate(vae, test, seed)}
    return vae
