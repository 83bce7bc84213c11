"""runs/verify_design.py on the tiny mesh: sizing group and NS component in one problem, the
recorded numbers consistent with each other, the pictures written, the surrogate named."""

import json

import pytest

from marsflap.cfd.testing import require_openfoam
from marsflap.surrogate import registry

from script_loader import load_script


def test_verify_design_on_the_tiny_mesh(tmp_path):
    require_openfoam()
    mod = load_script("verify_design")
    rec = tmp_path / "rec"
    assert mod.main(["--level", "tiny", "--n-periods", "2", "--n-procs", "1", "--out", str(tmp_path / "o"),
                     "--results", str(rec)]) == 0
    row = json.loads((rec / "result.json").read_text())
    assert row["surrogate"] == "default" and row["surrogate_label"] == registry.describe("default")
    assert row["level"] == "tiny" and len(row["CL_per_period"]) == 2
    # sized with the default, navier-stokes-v3 (10 g / AR 4 / k 0.2: Re 831.86, as `make size` prints)
    assert row["Re"] == pytest.approx(831.86, abs=0.1)
    # 2<L>_NS/W = <CL>_NS/<CL>_surrogate because the sizing balanced 2<L> = W with the surrogate
    assert row["lift_to_weight_NS"] == pytest.approx(row["CL_NS"] / row["CL_surrogate"], rel=1e-6)
    assert row["lift_to_weight_NS"] == pytest.approx(2 * row["L_NS_N"] / row["weight_N"], rel=1e-6)
    assert 0.5 < row["lift_to_weight_NS"] < 2.0
    assert (rec / "lift_history.png").stat().st_size > 0
    assert (rec / "flow_slice.png").stat().st_size > 0
