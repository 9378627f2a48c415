"""The perturbation sampler: T_init = T_approach · exp(ξ^), ξ ~ N(0, Σ)."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.geometry import invert_T, se3_log
from runtime.reaching.approach import face_down
from runtime.reaching.sampler import perturbation_covariance, sample_perturbed_poses


def test_sample_statistics_match_sigma() -> None:
    rng = np.random.default_rng(0)
    A = rng.normal(0.0, 1.0, (6, 6))
    scale = np.diag([0.02, 0.03, 0.01, 0.1, 0.05, 0.2])
    Sigma = scale @ (A @ A.T / 6.0 + np.eye(6)) @ scale
    T_approach = face_down(np.array([0.5, 0.1, 0.3]), 0.4)
    n = 40_000
    T = sample_perturbed_poses(T_approach, Sigma, n, np.random.default_rng(1))
    xi = se3_log(invert_T(T_approach) @ T)
    assert np.abs(xi.mean(axis=0)).max() < 4.0 * np.sqrt(np.diag(Sigma).max() / n)
    empirical = np.cov(xi.T)
    # Standard error of a covariance entry is about sqrt((S_ii S_jj + S_ij²) / n).
    d = np.sqrt(np.diag(Sigma))
    tolerance = 5.0 * np.sqrt((np.outer(d, d) ** 2 + Sigma**2) / n)
    assert np.all(np.abs(empirical - Sigma) < tolerance)


def test_translation_is_expressed_in_the_approach_frame() -> None:
    T_approach = face_down(np.array([0.5, 0.0, 0.3]), 0.0)
    Sigma = perturbation_covariance(0.01, 0.0)
    T = sample_perturbed_poses(T_approach, Sigma, 2000, np.random.default_rng(2))
    assert np.allclose(T[:, :3, :3], T_approach[:3, :3])
    assert np.isclose(np.std(T[:, 2, 3]), 0.01, rtol=0.1)


def test_zero_covariance_gives_the_approach_pose() -> None:
    T_approach = face_down(np.array([0.4, 0.2, 0.25]), 1.0)
    T = sample_perturbed_poses(T_approach, np.zeros((6, 6)), 5, np.random.default_rng(3))
    assert np.allclose(T, T_approach)


def test_bad_covariances_are_rejected() -> None:
    with pytest.raises(ValueError, match="symmetric"):
        sample_perturbed_poses(np.eye(4), np.ones((5, 5)), 1, np.random.default_rng(0))
    with pytest.raises(ValueError, match="non-negative"):
        perturbation_covariance(-0.1, 0.1)
