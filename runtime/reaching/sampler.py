"""The paper's start-pose perturbation: ``T_init = T_approach · exp(ξ^)``, ``ξ ~ N(0, Σ)`` on SE(3).

Twists are ``(v, ω)``: translation in metres first, rotation in radians second, both expressed in
the approach frame (right perturbation). Used for demonstration starts and robustness tests.
"""

from __future__ import annotations

import numpy as np

from runtime.geometry import FloatArray, se3_exp


def perturbation_covariance(sigma_pos_m: float, sigma_rot_rad: float) -> FloatArray:
    """Diagonal covariance ``Σ (6, 6)`` with the given per-axis standard deviations."""
    if sigma_pos_m < 0.0 or sigma_rot_rad < 0.0:
        raise ValueError(f"standard deviations must be non-negative, got {sigma_pos_m}, {sigma_rot_rad}")
    return np.diag([sigma_pos_m**2] * 3 + [sigma_rot_rad**2] * 3)


def sample_perturbed_poses(
    T_world_approach: FloatArray, Sigma: FloatArray, n: int, rng: np.random.Generator
) -> FloatArray:
    """Draw ``n`` perturbed poses around an approach pose.

    Args:
        T_world_approach: the canonical approach pose ``(4, 4)``.
        Sigma: covariance ``(6, 6)`` of the twist ``ξ = (v, ω)`` (metres, radians), symmetric PSD.
        n: number of poses.
        rng: the random generator (seed it for reproducible draws).

    Returns:
        ``T_world_init (n, 4, 4) = T_world_approach · exp(ξ_k^)``.
    """
    Sigma = np.asarray(Sigma, dtype=np.float64)
    if Sigma.shape != (6, 6) or not np.allclose(Sigma, Sigma.T):
        raise ValueError(f"Sigma must be a symmetric (6, 6) matrix, got shape {Sigma.shape}")
    xi = rng.multivariate_normal(np.zeros(6), Sigma, size=n, method="eigh")
    return np.asarray(T_world_approach @ se3_exp(xi))
