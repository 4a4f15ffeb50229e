"""Latents away from the generator's seams: z ~ U[-1,1]^n without the share where the
generator is steepest.

A generator maps the connected latent square onto grasps with separate modes (grasp types,
approaches, headings). Between two modes it must pass through grasps that belong to neither,
and there its Jacobian ‖∂G/∂z‖ is large: Tanielian et al. 2020 ("Learning disconnected
manifolds: a no GAN's land", ICML) prove that some mass must lie there and drop the latents
of highest Jacobian norm (their Jacobian-based truncation). `steady_latents` does that per
image: it draws a pool of latents, ranks them by the norm on that image, keeps the lowest
`keep` share and returns them in the order they were drawn. With `keep` 1 the latents are
exactly `sample_grasps`' uniform ones. The generator is not changed; only where z is drawn.
"""

from __future__ import annotations

import math

import torch
from torch.func import jacfwd, vmap

from graspwgan.gan.networks import Generator


def jacobian_norms(generator: Generator, features: torch.Tensor, z: torch.Tensor
                   ) -> torch.Tensor:
    """(N,) Frobenius norm of ∂decode/∂z of each latent (N, latent_dim) with its image's
    encoded features (N, depth_features), in network space (positions in half extents,
    the unit quaternion, the type softmax)."""
    def decode(zz: torch.Tensor, ff: torch.Tensor) -> torch.Tensor:
        return generator.decode(zz[None], ff[None])[0]

    with torch.no_grad():
        jac = vmap(jacfwd(decode, argnums=0))(z, features)
    return jac.flatten(1).norm(dim=1)


def pool_size(n: int, keep: float) -> int:
    """Latents drawn per image so that the kept share `keep` of them gives `n`."""
    return max(n, math.ceil(n / keep - 1e-9))


def steady_latents(generator: Generator, features: torch.Tensor, pool: torch.Tensor, n: int
                   ) -> torch.Tensor:
    """(B, n, dim): of each image's `pool` latents (B, P, dim), the `n` of lowest Jacobian
    norm on that image (`features` (B, depth_features)), in the order they were drawn."""
    b, p, dim = pool.shape
    if n >= p:
        return pool[:, :n]
    norms = jacobian_norms(generator, features.repeat_interleave(p, dim=0),
                           pool.reshape(-1, dim)).reshape(b, p)
    kept = torch.sort(torch.argsort(norms, dim=1, stable=True)[:, :n], dim=1).values
    return torch.gather(pool, 1, kept[..., None].expand(b, n, dim))
