"""The same designs sized with two models, and the relative moves (``marsflap.explore.model_comparisons``,
run by runs/design_moves.py)."""

import numpy as np

from marsflap.explore import model_comparisons as mc

from script_loader import load_script


def test_moves_between_two_models(tmp_path):
    same = mc.design_moves("default", "default", cases=[(0.01, 4.0, 0.2)])
    for key in mc.MOVE_QUANTITIES:
        assert same[f"{key}_change_percent"][0] == 0.0
    cols = mc.design_moves("default", "quasi-steady", cases=[(0.01, 4.0, 0.2), (0.1, 2.0, 0.4)])
    # a higher <CL> at the same weight needs a smaller wing: R moves against <CL>, as sqrt at fixed U_ref
    dcl = cols["CL_change_percent"] / 100.0
    dR = cols["R_change_percent"] / 100.0
    assert np.all(np.sign(dR) == -np.sign(dcl))
    np.testing.assert_allclose(1.0 + dR, (1.0 + dcl) ** -0.5, rtol=2e-3)    # eq. 11-12: S ~ 1/<CL>, R ~ sqrt(S)
    mc.design_moves_markdown(cols, tmp_path / "m.md", "t")
    text = (tmp_path / "m.md").read_text()
    assert "| 100 | 2 | 0.4 |" in text and "flight time (min): change" in text


def test_the_power_model_alone_moves_only_the_power(tmp_path):
    """Same surrogate, upper bound -> eq. 16-18: the wing and kinematics stay, the power can only drop
    (Xi(a + b) <= Xi(a) + Xi(b)) and the flight time rise."""
    mod = load_script("design_moves")
    cols = mc.design_moves("quasi-steady", "quasi-steady", cases=[(0.01, 4.0, 0.2), (0.1, 2.0, 0.2)],
                     power_from="upper-bound", power_to="eq16-18")
    for key in ("R", "f", "Re", "CL"):
        np.testing.assert_allclose(cols[f"{key}_change_percent"], 0.0, atol=1e-9)
    assert np.all(cols["P_specific_W_per_kg_change_percent"] < 0)
    assert np.all(cols["flight_time_min_change_percent"] > 0)
    assert load_script("design_moves").main(["--from", "quasi-steady", "--to", "quasi-steady", "--to-power-model", "eq16-18",
                     "--out", str(tmp_path)]) == 0
    title = (tmp_path / "design_moves.md").read_text().splitlines()[0]
    assert "power upper-bound ->" in title and title.endswith("power eq16-18")
