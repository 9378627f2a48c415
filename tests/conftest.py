"""Hypothesis settings for the whole suite: no clock decides a test, and a failure prints the blob that
reproduces it (``@reproduce_failure``).

Two profiles: ``dev`` (the default: random examples, so local runs keep exploring) and ``ci``
(derandomized: the same examples on every run, selected when the environment has ``CI=true``, as
``.ci/run`` sets it). Both turn off hypothesis's per-example deadline and its too-slow health check,
the two places where it would let elapsed time fail a test on a slow or loaded machine. (Hypothesis
detects CI itself and would load a built-in ``ci`` profile; this one replaces it.)
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

_UNTIMED = {"deadline": None, "print_blob": True, "suppress_health_check": [HealthCheck.too_slow]}
settings.register_profile("dev", derandomize=False, **_UNTIMED)  # type: ignore[arg-type]
settings.register_profile("ci", derandomize=True, **_UNTIMED)  # type: ignore[arg-type]
settings.load_profile("ci" if os.environ.get("CI", "").lower() == "true" else "dev")
