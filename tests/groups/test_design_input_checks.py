"""Bad design inputs in the API (a problem script over HoverSizing / HoverVehicle, and size_design)
are reported up front, naming the variable, its value and the allowed range, not as a symptom
further down (``Re must be finite``, a singular Jacobian)."""

import numpy as np
import openmdao.api as om
import pytest

from marsflap.api import HoverSizing, HoverVehicle, size_design
from marsflap.variables import VARIABLES


def _run(cls, **values):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("vehicle", cls(num_nodes=2, domain_check="ignore"), promotes=["*"])
    prob.setup()
    for name, value in values.items():
        prob.set_val(name, value)
    prob.run_model()
    return prob


@pytest.mark.parametrize("cls", [HoverSizing, HoverVehicle])
@pytest.mark.parametrize("values, message", [
    ({"aspect_ratio": [4.0, 0.0]}, r"aspect_ratio = 0 \(node 1\) is outside the allowed range \(0, 20\]"),
    ({"aspect_ratio": [-2.0, 4.0]}, r"aspect_ratio = -2 \(node 0\) is outside the allowed range \(0, 20\]"),
    ({"aspect_ratio": [np.nan, 4.0]}, r"aspect_ratio must be finite; got .*nan.* at node 0"),
    ({"mass": [1e-320, 0.01]}, r"mass = .* kg \(node 0\) is outside the allowed range \[1e-06, 1000\] kg"),
    ({"mass": [0.01, 0.0]}, r"mass = 0 kg \(node 1\) is outside the allowed range \[1e-06, 1000\] kg"),
])
def test_problem_script_names_the_bad_input(cls, values, message):
    with pytest.raises(om.AnalysisError, match=message) as info:
        _run(cls, **values)
    assert "Re must be finite" not in str(info.value) and "full rank" not in str(info.value)


def test_the_ends_of_the_mass_range_size():
    lo, hi = VARIABLES["mass"].low, VARIABLES["mass"].high
    prob = _run(HoverSizing, mass=[lo, hi])
    np.testing.assert_allclose(2.0 * prob.get_val("lift") / (prob.get_val("mass") * prob.get_val("g")), 1.0,
                               atol=1e-9)


@pytest.mark.parametrize("kwargs, message", [
    (dict(mass=0.01, aspect_ratio=0.0), r"aspect_ratio = 0 \(node 0\) is outside the allowed range \(0, 20\]"),
    (dict(mass=1e-320), r"mass = .* kg \(node 0\) is outside the allowed range \[1e-06, 1000\] kg"),
    (dict(mass=0.01, reduced_frequency=0.0), r"reduced_frequency = 0 \(node 0\) .* \(0, 5\]"),
    (dict(mass=0.01, altitude=1000.0),
     r"altitude = 1000 m is given but atmosphere 'mars-paper' does not depend on altitude; "
     r"altitude is allowed only with mars-glenn, earth-isa"),
])
def test_size_design_names_the_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        size_design(**kwargs)


def test_size_design_altitude_default_and_given():
    sea = size_design(0.01, atmosphere="earth-isa", domain_check="ignore")
    high = size_design(0.01, atmosphere="earth-isa", altitude=3000.0, domain_check="ignore")
    assert sea["rho"][0] == pytest.approx(1.225, rel=1e-6)            # ISA sea level
    assert high["rho"][0] == pytest.approx(0.9091, rel=1e-3)          # ISA 3000 m (ISO 2533)


def _checkers(monkeypatch):
    """{variable: set of the classes of the components that checked its range} while the fixture
    is active (every range check of a table variable goes through marsflap.variables), and every
    direct ``check_range`` call on a variable of the table by any marsflap module."""
    import sys

    import marsflap.variables as variables
    seen = {}
    own = variables._own_checks

    def spy_own(comp):
        names = own(comp)
        for name in names:
            seen.setdefault(name, set()).add(type(comp).__name__)
        return names
    monkeypatch.setattr(variables, "_own_checks", spy_own)
    for mod in [m for n, m in sys.modules.items() if n.startswith("marsflap.") and m is not None]:
        original = getattr(mod, "check_range", None)
        if original is None or mod.__name__ in ("marsflap.variables", "marsflap.physics.validation"):
            continue

        def spy_range(name, *args, _original=original, _module=mod.__name__, **kwargs):
            if name in VARIABLES:
                seen.setdefault(name, set()).add(_module)
            return _original(name, *args, **kwargs)
        monkeypatch.setattr(mod, "check_range", spy_range)
    return seen


def test_the_mass_range_is_checked_once_where_it_enters(monkeypatch, capsys):
    """Issue 21: one `marsflap size` checked the mass range 4 times (the argument parser, size_design,
    LiftWeightBalance, BatteryEndurance; FlappingPower too).  Now LiftWeightBalance, where the mass
    enters the sizing, is the one place, through the CLI and the API alike, and each other range of a
    design input has one checker as well."""
    from marsflap.cli import main
    seen = _checkers(monkeypatch)
    assert main(["size", "--mass", "10g", "--json"]) == 0
    capsys.readouterr()
    assert seen["mass"] == {"LiftWeightBalance"}
    for name in ("aspect_ratio", "reduced_frequency", "mach_max", "battery_fraction", "specific_energy",
                 "efficiency", "wing_mass_fraction"):
        assert len(seen[name]) == 1, (name, seen[name])
    seen.clear()
    size_design([0.01, 0.2], 3.0, 0.4, power=True, domain_check="ignore")
    assert seen["mass"] == {"LiftWeightBalance"}


def test_a_bad_mass_is_one_clear_error(monkeypatch):
    from marsflap.variables import InputRangeError
    seen = _checkers(monkeypatch)
    with pytest.raises(InputRangeError) as info:
        size_design([0.01, 2000.0], power=True, domain_check="ignore")
    assert str(info.value) == "mass = 2000 kg (node 1) is outside the allowed range [1e-06, 1000] kg"
    assert isinstance(info.value, ValueError) and isinstance(info.value, om.AnalysisError)
    assert seen["mass"] == {"LiftWeightBalance"}


def test_a_component_used_alone_still_checks_its_inputs():
    """The once-rule is per model: FlappingPower and BatteryEndurance skip the mass in a vehicle model
    (LiftWeightBalance checks it), but each checks it when it is the first to read it."""
    from marsflap.components.battery_endurance import BatteryEndurance
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("e", BatteryEndurance(num_nodes=1), promotes=["*"])
    prob.setup()
    prob.set_val("mass", 2000.0)
    with pytest.raises(om.AnalysisError, match=r"^mass = 2000 kg \(node 0\) is outside the allowed range"):
        prob.run_model()


@pytest.mark.parametrize("k_convention, k, message", [
    ("paper", 0.05, "reduced_frequency = 0.05 with aspect_ratio = 2 gives a flapping amplitude Phi = 286.5 deg "
                    "(node 1); eq. 13 allows at most 90 deg (k AR >= 0.318)"),
    ("consistent", 0.1, "reduced_frequency = 0.1 with aspect_ratio = 2 gives a flapping amplitude Phi = 286.5 deg "
                        "(node 1); eq. 13 allows at most 90 deg (k AR >= 0.637)"),
])
def test_the_amplitude_limit_is_checked_once_in_kinematics(monkeypatch, k_convention, k, message):
    """Issue 21: the Phi <= 90 deg limit of eq. 13 was checked by size_design before the model and
    again by Kinematics; Kinematics, where Phi is computed, is now the one check."""
    import marsflap.components.kinematics as kinematics
    import marsflap.explore.sizing as sizing
    from marsflap.variables import InputRangeError
    calls = []
    real = kinematics.check_flap_amplitude
    monkeypatch.setattr(kinematics, "check_flap_amplitude", lambda *a, **kw: calls.append(a) or real(*a, **kw))
    monkeypatch.setattr(sizing, "check_amplitude", lambda *a, **kw: pytest.fail("checked before the model"))
    with pytest.raises(InputRangeError) as info:
        size_design(0.01, [4.0, 2.0], [0.2, k], k_convention=k_convention, domain_check="ignore")
    assert str(info.value) == message and isinstance(info.value, ValueError)
    assert calls
    calls.clear()
    size_design(0.01, 4.0, 0.2, k_convention=k_convention, domain_check="ignore")
    assert calls
