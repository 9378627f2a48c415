"""The suite's hypothesis profiles (tests/conftest.py): no deadline, no too-slow health check, the
reproducing blob printed, and the CI profile derandomized and chosen by ``CI=true``."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings


def test_no_clock_decides_a_property_test_and_failures_print_their_blob() -> None:
    for name in ("dev", "ci"):
        profile = settings.get_profile(name)
        assert profile.deadline is None and profile.print_blob
        assert HealthCheck.too_slow in profile.suppress_health_check
    assert settings.get_profile("ci").derandomize and not settings.get_profile("dev").derandomize


def test_the_loaded_profile_follows_the_ci_variable() -> None:
    expected = settings.get_profile("ci" if os.environ.get("CI", "").lower() == "true" else "dev")
    assert settings.default.derandomize == expected.derandomize
    assert settings.default.deadline is None and settings.default.print_blob
