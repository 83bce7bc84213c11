"""runs/box_study.py: the dry run prints the plan's commands, a bad pass is refused (the plan itself:
tests/campaign/test_resolution_plan.py)."""

import pytest

from script_loader import load_script


def test_dry_run_prints_the_commands_and_bad_pass_is_refused(capsys):
    mod = load_script("box_study")
    assert mod.main(["--dry-run", "--passes", "edges"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 2 and all("--refinement edges" in line for line in out)
    with pytest.raises(SystemExit):
        mod.main(["--passes", "mesh,superfine"])
    assert "'superfine' is unknown" in capsys.readouterr().err
