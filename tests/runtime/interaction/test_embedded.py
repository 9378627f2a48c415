"""Embedded policy names (``embedded``, ``embedded:<profile>``, ``embedded:<float>``), the shipped noise
profiles, and the fit of a skill's noise level from a sweep."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from runtime.interaction.embedded import (
    PROFILE_DIR,
    PolicyNameError,
    embedded_policy,
    fit_level,
    noise_profile,
    profile_names,
    read_profile,
)
from runtime.interaction.scripted import Noise, NoiseProfile
from runtime.interaction.trials import load_cases


def test_names_map_to_profiles() -> None:
    assert noise_profile("embedded") == NoiseProfile() == noise_profile("embedded:clean")
    assert noise_profile("embedded:0.25") == NoiseProfile(0.25)
    assert embedded_policy("embedded:2", seed=1).noise == Noise.at_level(2.0)
    assert embedded_policy("embedded:2", seed=1).profile is None
    assert "noisy-80" in profile_names()


def test_noisy_80_gives_each_catalogue_skill_its_own_level() -> None:
    shipped = read_profile(PROFILE_DIR / "noisy-80.yaml")
    assert shipped.target == 0.8
    instructions = {c.step.instruction for c in load_cases()}
    assert {s.instruction for s in shipped.skills.values()} == instructions
    profile = noise_profile("embedded:noisy-80")
    levels = {profile.level(i) for i in instructions}
    assert len(levels) > 1, "a per-skill profile, not one level"
    assert profile.level("an instruction no skill has") == shipped.default
    policy = embedded_policy("embedded:noisy-80", seed=3)
    some = next(iter(shipped.skills.values()))
    policy.reset(some.instruction)
    assert policy.noise == Noise.at_level(some.level)


def test_a_profile_draws_the_same_offsets_as_its_uniform_level() -> None:
    """The offset of an execution is the level's scale times the same normal draws either way."""
    uniform = embedded_policy("embedded:1.5", seed=9)
    profiled = type(uniform)(NoiseProfile(0.0, (("pick up the butter", 1.5),)), rng=np.random.default_rng(9))
    uniform.reset("pick up the butter")
    profiled.reset("pick up the butter")
    assert np.allclose(uniform._offset_m, profiled._offset_m)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("openpi", "not an embedded policy"),
        ("embedded:loud", "unknown level `loud`"),
        ("embedded:-1", ">= 0"),
        ("embedded:nan", ">= 0"),
        ("embedded:../noisy-80", "unknown level"),
    ],
)
def test_bad_names_say_what_is_wrong(name: str, message: str) -> None:
    with pytest.raises(PolicyNameError, match=message):
        noise_profile(name)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("target: [1\n", "not valid YAML"),
        ("target: 0.8\n", "default: Field required"),
        (
            "target: 0.8\ndefault: 1\ntrials: 5\ncommand: x\nskills: {S1: {instruction: pick, level: -1}}\n",
            r"skills\.S1\.level: Input should be greater than or equal to 0",
        ),
        ("target: 0.8\ndefault: 1\ntrials: 5\ncommand: x\nskills: {}\nextra: 1\n", "extra: Extra inputs"),
    ],
)
def test_bad_profile_files_name_the_file_and_key(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PolicyNameError, match=message) as info:
        read_profile(path)
    assert str(path) in str(info.value)


def test_fit_interpolates_the_crossing() -> None:
    assert fit_level({0.0: 1.0, 1.0: 0.9, 2.0: 0.7}, 0.8) == pytest.approx(1.5)
    assert fit_level({0.5: 1.0, 1.0: 0.6}, 0.8) == pytest.approx(0.75)


def test_fit_pools_a_noisier_level_that_did_better() -> None:
    # 0.7 at level 1 then 0.9 at level 2 is sampling: both pool to 0.8, so 80% is reached at level 1
    # and 75% between levels 2 (0.8) and 3 (0.5).
    assert fit_level({0.0: 1.0, 1.0: 0.7, 2.0: 0.9, 3.0: 0.5}, 0.8) == pytest.approx(1.0)
    assert fit_level({0.0: 1.0, 1.0: 0.7, 2.0: 0.9, 3.0: 0.5}, 0.75) == pytest.approx(2.0 + 0.05 / 0.3)


def test_fit_weights_rates_by_their_trials() -> None:
    measured = {0.0: 1.0, 1.0: 0.7, 2.0: 0.9, 3.0: 0.5}
    # 7/10 then 27/30 pool to 34/40 = 0.85: 80% is crossed between levels 2 and 3.
    weighted = fit_level(measured, 0.8, {0.0: 20, 1.0: 10, 2.0: 30, 3.0: 20})
    assert weighted == pytest.approx(2.0 + 0.05 / 0.35)
    assert fit_level(measured, 0.8) == pytest.approx(1.0)


def test_fit_at_the_ends_of_the_sweep() -> None:
    assert fit_level({0.5: 0.6, 1.0: 0.4}, 0.8) == 0.5
    assert fit_level({0.5: 1.0, 4.0: 0.95}, 0.8) == 4.0
    with pytest.raises(ValueError, match="no measured"):
        fit_level({}, 0.8)


def test_bench_skills_fit_writes_a_profile_that_loads(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """`bench_skills.py --fit` from sweep tallies to a profile file that ``read_profile`` accepts."""
    import importlib.util
    import json

    root = Path(__file__).resolve().parents[3]
    spec = importlib.util.spec_from_file_location("bench_skills", root / "benchmarks" / "bench_skills.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "bench_skills", bench)  # dataclasses look their module up
    spec.loader.exec_module(bench)
    rows = [
        {"skill": sid, "perturbed": False, "policy": f"embedded:{lv}", "trials": 10, "successes": k}
        for sid in ("S1", "S2")
        for lv, k in ((0, 10), (1, 9), (2, 6))
    ]
    rows += [{"skill": "S1", "perturbed": False, "policy": "embedded:1", "trials": 10, "successes": 7}]
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps(rows), encoding="utf-8")
    out = tmp_path / "p.yaml"
    assert bench.main(["--fit", str(sweep), "--target", "0.8", "--write", str(out)]) == 0
    profile = read_profile(out)
    assert profile.skills["S1"].trials[1.0] == 20 and profile.skills["S1"].measured[1.0] == 0.8
    assert profile.skills["S1"].level == pytest.approx(1.0)
    assert profile.skills["S2"].level == pytest.approx(1 + 0.1 / 0.3, abs=1e-3)
    assert "fitted to 80%" in capsys.readouterr().out
    bad = tmp_path / "bad.json"
    bad.write_text('{"not": "a sweep"}', encoding="utf-8")
    assert bench.main(["--fit", str(bad)]) == 2
