"""The shared range check (marsflap.physics.validation): the value unrounded, NaN with the allowed
range, and inclusive bounds that OpenMDAO's finite-difference probes may step just past."""

import numpy as np
import openmdao.api as om
import pytest

from marsflap.physics.validation import INCLUSIVE_BOUND_RTOL, check_range, format_value


@pytest.mark.parametrize("value, text", [(2000.0, "2000"), (np.float64(0.0), "0"), (1e-320, "1e-320"),
                                         (1 + 2.2e-16, "1.0000000000000002"), (np.nan, "nan"),
                                         (np.float64(np.inf), "inf"), (0.05, "0.05"), (1 + 0j, "1")])
def test_values_are_shown_unrounded_without_numpy_wrappers(value, text):
    assert format_value(value) == text


def test_a_value_just_outside_is_not_rounded_into_the_range():
    # %g showed 1e-320 as 9.99989e-321 and 1.0000004 as 1 (in range on a bound of 1); repr-precise text reads back
    with pytest.raises(ValueError, match=r"^m = 1000\.5 kg \(node 0\) is outside the allowed range \[1e-06, 1000\] kg$"):
        check_range("m", [1000.5], 1e-6, 1e3, units="kg")
    with pytest.raises(ValueError, match=r"^x = 1\.00001 \(node 1\) is outside the allowed range \(0, 1\)$"):
        check_range("x", [0.5, 1.00001], 0.0, 1.0, low_inclusive=False, high_inclusive=False)


def test_nan_names_the_value_and_the_allowed_range():
    with pytest.raises(ValueError) as info:
        check_range("aspect_ratio", np.array([4.0, np.nan]), 0.0, 20.0, low_inclusive=False)
    assert str(info.value) == "aspect_ratio must be finite; got nan at node 1; the allowed range is (0, 20]"
    assert "np.float64" not in str(info.value)


def test_inclusive_bounds_accept_the_finite_difference_probe_exclusive_and_zero_bounds_do_not():
    probe = 1.0 + 1e-9 + 1e-6            # OpenMDAO's check_sparsity: 1e-9 relative perturbation + 1e-6 step
    assert probe < 1.0 + INCLUSIVE_BOUND_RTOL
    check_range("efficiency", probe, 0.0, 1.0, low_inclusive=False)
    with pytest.raises(ValueError, match="efficiency = 1.5 "):
        check_range("efficiency", 1.5, 0.0, 1.0, low_inclusive=False)
    with pytest.raises(ValueError, match=r"outside the allowed range \[0, 1\)"):
        check_range("structure_fraction", 1.0, 0.0, 1.0, high_inclusive=False)
    with pytest.raises(ValueError, match=r"P = -1e-12 W"):
        check_range("P", -1e-12, 0.0, None, units="W")


def test_battery_endurance_at_efficiency_one_survives_the_sparsity_probe():
    """``openmdao check -c sparsity`` perturbs efficiency = 1 (the default) upward; it used to end in
    'efficiency = 1 (node 0) is outside the allowed range (0, 1]'."""
    from marsflap.components.battery_endurance import BatteryEndurance
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("endurance", BatteryEndurance(num_nodes=2), promotes=["*"])
    prob.setup()
    prob.set_val("efficiency", 1.0)
    prob.run_model()
    assert list(prob.model.endurance.check_sparsity(out_stream=None)) == []
    prob.set_val("efficiency", 1.2)
    with pytest.raises(om.AnalysisError, match=r"efficiency = 1\.2 \(node 0\) is outside the allowed range \(0, 1\]"):
        prob.run_model()
