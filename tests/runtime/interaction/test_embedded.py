"""Embedded policy names (``embedded``, ``embedded:<profile>``, ``embedded:<float>``), the shipped noise
profiles (their listed levels, the per-skill defaults of unlisted instructions), and the fits of a
skill's noise level from a sweep."""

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
from runtime.interaction.scripted import Noise, NoiseProfile, template_pattern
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
    assert all(profile.level(s.instruction) == s.level for s in shipped.skills.values())
    policy = embedded_policy("embedded:noisy-80", seed=3)
    some = next(iter(shipped.skills.values()))
    policy.reset(some.instruction)
    assert policy.noise == Noise.at_level(some.level)


def test_noisy_80_gives_an_unlisted_instruction_its_skills_default() -> None:
    """Every library skill has a default entry on its own template; an unlisted call of a generated
    program (another object, another target) takes it, a listed one keeps its fitted level."""
    from lilo_dsl.skills import load_library
    from lilo_dsl.worlds import shipped_library

    shipped = read_profile(PROFILE_DIR / "noisy-80.yaml")
    library = load_library(shipped_library("libero"))
    assert {s: d.template for s, d in shipped.defaults.items()} == {
        s: spec.instruction for s, spec in library.skills.items()
    }
    profile = shipped.profile()
    for skill, instruction in [
        ("pick", "pick up the ketchup"),
        ("place", "put the ketchup in the basket"),
        ("place", "put the white mug to the left of the plate"),
        ("stack", "stack the black bowl on the plate"),
        ("open", "open the bottom drawer"),
        ("turn_off", "turn off the stove"),
    ]:
        assert profile.level(instruction) == shipped.defaults[skill].level, instruction
    assert profile.level("pick up the alphabet soup") == shipped.skills["S1"].level
    for d in shipped.defaults.values():
        assert bool(d.cells) != bool(d.from_skills), "fitted on cells, or the median of listed skills"
        assert set(d.measured) == set(d.trials) and (not d.cells or d.measured)


def test_a_listed_instruction_wins_then_the_most_specific_template() -> None:
    profile = NoiseProfile(
        1.0,
        (("put the milk in the basket", 4.0),),
        (("put the {obj} {relation} the {target}", 2.0), ("put the {obj} in the {target}", 3.0)),
    )
    assert profile.level("put the milk in the basket") == 4.0
    assert profile.level("put the ketchup in the basket") == 3.0
    assert profile.level("put the ketchup to the left of the basket") == 2.0
    assert profile.level("pick up the ketchup") == 1.0
    assert profile.level("put the ketchup") == 1.0, "a placeholder stands for at least one character"
    tie = NoiseProfile(0.0, (), (("{a} the {b}", 5.0), ("{c} the {d}", 6.0)))
    assert tie.level("pick the mug") == 5.0, "of equally specific templates the first"


def test_a_templates_only_profile_is_a_profile_not_one_level() -> None:
    policy = type(embedded_policy())(NoiseProfile(0.0, (), (("pick up the {obj}", 2.0),)))
    policy.reset("pick up the milk")
    assert policy.noise == Noise.at_level(2.0)
    policy.reset("turn on the stove")
    assert policy.noise == Noise()


@pytest.mark.parametrize(
    ("template", "message"),
    [
        ("pick up the {obj", "a brace outside"),
        ("pick up the }", "a brace outside"),
        ("{obj} {b}", "no literal"),
    ],
)
def test_a_bad_template_says_what_is_wrong(template: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        template_pattern(template)


_PROFILE = """target: 0.8
default: 1
trials: 5
command: x
skills: {S1: {instruction: pick up the can, level: 0.5}}
"""
"""A profile file as they were written before ``defaults`` existed."""


def test_a_profile_file_without_defaults_still_reads(tmp_path: Path) -> None:
    """Profiles written before ``defaults`` existed: every unlisted instruction gets ``default``."""
    path = tmp_path / "old.yaml"
    path.write_text(_PROFILE.replace("default: 1", "default: 1.5"), encoding="utf-8")
    old = read_profile(path)
    assert old.defaults == {}
    assert old.profile().level("pick up the can") == 0.5
    assert old.profile().level("pick up the ketchup") == 1.5


def test_a_profile_file_with_defaults_reads_its_templates(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(
        _PROFILE
        + "defaults:\n  pick: {template: 'pick up the {obj}', level: 0.9, cells: [pick milk],"
        + " measured: {0.5: 0.9, 1.0: 0.7}, trials: {0.5: 10, 1.0: 10}}\n"
        + "  close: {template: 'close the {obj}', level: 1.25, from_skills: [S1]}\n",
        encoding="utf-8",
    )
    profile = read_profile(path).profile()
    assert profile.level("pick up the milk") == 0.9
    assert profile.level("close the top drawer") == 1.25
    assert profile.level("pick up the can") == 0.5


@pytest.mark.parametrize(
    ("defaults", "message"),
    [
        ("{pick: {template: 'pick up the {obj', level: 1}}", r"defaults\.pick\.template: .*a brace outside"),
        ("{pick: {template: 'pick up the {obj}', level: -1}}", r"defaults\.pick\.level: .*greater than"),
        ("{pick: {template: 'pick up the {obj}'}}", r"defaults\.pick\.level: Field required"),
        (
            "{pick: {template: 'pick {x}', level: 1}, grab: {template: 'pick {x}', level: 2}}",
            "more than once",
        ),
        ("{close: {template: 'close the {obj}', level: 1, from_skills: [S9]}}", "S9 not among the skills"),
        ("{pick: {template: 'pick up the {obj}', level: 1, colour: red}}", r"defaults\.pick\.colour: Extra"),
    ],
)
def test_bad_defaults_name_the_file_and_key(tmp_path: Path, defaults: str, message: str) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(_PROFILE + f"defaults: {defaults}\n", encoding="utf-8")
    with pytest.raises(PolicyNameError, match=message) as info:
        read_profile(path)
    assert str(path) in str(info.value)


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


def test_bench_skills_fit_defaults_writes_per_skill_levels_and_keeps_the_listed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """`bench_skills.py --fit-defaults` from coverage sweeps: a swept skill's level fitted on its cells
    pooled (canonical starts, setups by ``--setup-policy`` only), an unswept skill with listed
    instructions the median of theirs, the listed levels untouched; `--fit --update` keeps them."""
    import importlib.util
    import json

    root = Path(__file__).resolve().parents[3]
    spec = importlib.util.spec_from_file_location("bench_skills", root / "benchmarks" / "bench_skills.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "bench_skills", bench)
    spec.loader.exec_module(bench)
    base = tmp_path / "base.yaml"
    base.write_text(
        "target: 0.8\ndefault: 1\ntrials: 5\ncommand: the listed fit\nskills:\n"
        "  S1: {instruction: close the bottom drawer, level: 1.5}\n"
        "  S2: {instruction: close the top drawer, level: 2.5}\n"
        "  S3: {instruction: pick up the can, level: 0.5}\n",
        encoding="utf-8",
    )

    def row(skill: str, category: str, level: float, k: int, **kw: object) -> dict[str, object]:
        unit = {"skill": skill, "category": category, "target": None, "relation": None, "start": "canonical"}
        unit |= {"trials": 10, "seed": 0, "policy": f"embedded:{level}", "setup_policy": "embedded:noisy"}
        return {**unit, **kw, "successes": k, "failures": {}, "refused": None}

    rows = [row("pick", c, lv, k) for c in ("milk", "ketchup") for lv, k in ((1, 10), (2, 6))]
    rows += [row("pick", "milk", 2, 0, start="perturbed")]  # not a canonical start: left out
    rows += [row("place", "milk", lv, k, target="basket", relation="in") for lv, k in ((1, 9), (3, 5))]
    rows += [row("place", "milk", 3, 0, target="basket", relation="in", setup_policy="embedded")]
    sweep = tmp_path / "cov.json"
    sweep.write_text(json.dumps({"command": "bench_coverage.py ...", "tallies": rows}), encoding="utf-8")
    out = tmp_path / "p.yaml"
    argv = ["--fit-defaults", str(sweep), "--setup-policy", "embedded:noisy", "--update", str(base)]
    assert bench.main([*argv, "--write", str(out)]) == 0
    fitted = read_profile(out)
    pick = fitted.defaults["pick"]
    assert pick.template == "pick up the {obj}" and pick.cells == ["pick ketchup", "pick milk"]
    assert pick.trials == {1.0: 20, 2.0: 20} and pick.level == pytest.approx(1.5)
    assert fitted.defaults["place"].level == pytest.approx(1 + 0.1 / 0.4 * 2, abs=1e-3)
    assert fitted.defaults["place"].cells == ["place milk → basket (in)"]
    close = fitted.defaults["close"]
    assert close.level == 2.0 and close.from_skills == ["S1", "S2"] and not close.cells
    assert "open" not in fitted.defaults, "no cell and no listed instruction: the profile's default"
    assert fitted.skills == read_profile(base).skills and fitted.default == 1.0
    assert fitted.command.startswith("the listed fit; bench_coverage.py ...; benchmarks/bench_skills.py")
    assert fitted.profile().level("pick up the ketchup") == pytest.approx(1.5)
    assert "fitted to 80%" in capsys.readouterr().out
    listed = tmp_path / "listed.json"
    listed.write_text(
        json.dumps(
            [{"skill": "S1", "perturbed": False, "policy": "embedded:1", "trials": 10, "successes": 8}]
        ),
        encoding="utf-8",
    )
    again = tmp_path / "again.yaml"
    assert bench.main(["--fit", str(listed), "--update", str(out), "--write", str(again)]) == 0
    assert read_profile(again).defaults == fitted.defaults
    bad = tmp_path / "bad.json"
    bad.write_text('[{"not": "a coverage sweep"}]', encoding="utf-8")
    assert bench.main(["--fit-defaults", str(bad), "--update", str(base)]) == 2
    assert "not a sweep written by bench_coverage.py" in capsys.readouterr().err
