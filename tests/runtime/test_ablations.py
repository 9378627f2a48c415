"""An ablation that cannot change a policy is refused: ``--ablation no-masking`` with a policy that reads
no pixels exits 2 with one line saying why, from ``lilo run`` and ``lilo bench``, before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from lilo_dsl import cli as lilo_cli
from runtime.ablations import reads_pixels, refusal, repairs

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("policy", ["embedded", "embedded:noisy-80", "embedded:2"])
def test_run_refuses_no_masking_for_the_scripted_policy(
    policy: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code = lilo_cli.main(
        ["run", str(ROOT / "tasks" / "stove_moka.lilo"), "--policy", policy, "--ablation", "no-masking"]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [f"lilo run: {refusal(policy, 'no-masking')}"]
    assert f"cannot change policy `{policy}`: it reads no pixels" in err[0]


def test_bench_refuses_no_masking_for_the_scripted_policy(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bench"
    code = lilo_cli.main(["bench", "T1", "--trials", "1", "--ablation", "no-masking", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [f"lilo bench: {refusal('embedded', 'no-masking')}"]
    assert not out.exists(), "nothing ran"


def test_run_refuses_an_ablation_outside_the_sim_world(capsys: pytest.CaptureFixture[str]) -> None:
    code = lilo_cli.main(
        ["run", str(ROOT / "tasks" / "stove_moka.lilo"), "--world", "symbolic", "--ablation", "no-reaching"]
    )
    assert code == 2
    assert capsys.readouterr().err.strip() == "lilo run: --ablation needs --world sim"


def test_only_pixel_policies_can_be_run_without_masking() -> None:
    assert not reads_pixels("embedded") and not reads_pixels("embedded:noisy-80")
    assert reads_pixels("openpi://127.0.0.1:8000") and reads_pixels("http://127.0.0.1:8777")
    assert refusal("openpi://127.0.0.1:8000", "no-masking") is None
    assert reads_pixels("learned") and reads_pixels("learned:/tmp/x.pt")
    assert refusal("learned", "no-masking") is None and refusal("learned:/tmp/x.pt", "no-masking") is None
    assert refusal("embedded", "no-reaching") is None and refusal("embedded", "no-recovery") is None
    assert refusal("embedded", None) is None


def test_no_repair_runs_in_any_world_and_only_it_and_no_recovery_turn_repair_off(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code = lilo_cli.main(
        ["run", str(ROOT / "tasks" / "table_org.lilo"), "--world", "symbolic", "--ablation", "no-repair"]
    )
    assert code == 0, capsys.readouterr().err
    assert [a for a in (None, "no-recovery", "no-repair", "no-reaching", "no-masking") if not repairs(a)] == [
        "no-recovery",
        "no-repair",
    ]
