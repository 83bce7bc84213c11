"""The variable table (marsflap.variables, issue 21 item 2) is what the components declare: every
component variable whose name is in the table has the table's units and description (optionally
followed by `` [model label]``, e.g. the surrogate's), every component class of the package is
covered, and the report tables (size_design's outputs, the DOE columns, the power report and the CLI
keys) take their units from it and convert on a run model."""

import inspect
import pkgutil
from importlib import import_module

import numpy as np
import openmdao.api as om
import pytest

import marsflap.components
from marsflap.variables import VARIABLES, InputRangeError, add_input, check, report_keys, report_units

#: models whose components are checked: (group path, options)
MODELS = [
    ("marsflap.groups.hover_sizing:HoverSizing", {}),
    ("marsflap.groups.hover_vehicle:HoverVehicle", {}),
    ("marsflap.groups.hover_vehicle:HoverVehicle", {"power_model": "upper-bound"}),
    ("marsflap.groups.hover_vehicle:HoverVehicle", {"aero_power_source": "input"}),
    ("marsflap.groups.hover_vehicle:HoverVehicle", {"kinematics_inputs": True, "surrogate": "quasi-steady-kinematics"}),
    ("marsflap.groups.hover_vehicle:HoverVehicle", {"kinematics_inputs": True, "power_model": "upper-bound"}),
    ("marsflap.groups.mission_sizing:MissionSizing", {}),
    ("marsflap.groups.mission_sizing:MissionSizing", {"wing_mass_model": "areal", "pitch_actuated": False}),
    ("marsflap.groups.mission_sizing:MissionSizing", {"kinematics_inputs": True}),
    ("marsflap.components.navier_stokes_verification:NavierStokesVerification", {"domain_check": None}),
]

#: component classes not in the models above, with the reason
NOT_CHECKED = {}


def _setup(path, options):
    module, name = path.split(":")
    cls = getattr(import_module(module), name)
    prob = om.Problem(reports=False)
    options = {"domain_check": "ignore", **options}
    if options["domain_check"] is None:             # a component without the option
        del options["domain_check"]
    prob.model.add_subsystem("m", cls(num_nodes=2, **options), promotes=["*"])
    prob.setup()
    return prob


def _declared(prob):
    """(component class, variable name, units, desc) of every component variable of the model."""
    from openmdao.core.component import Component
    for comp in prob.model.system_iter(recurse=True, typ=Component):
        for rel, meta in comp.get_io_metadata(metadata_keys=["units", "desc"], return_rel_names=True).items():
            yield type(comp).__name__, rel, meta["units"], meta["desc"]


@pytest.fixture(scope="module")
def declared():
    return {(path, tuple(sorted(o.items()))): list(_declared(_setup(path, o))) for path, o in MODELS}


def _matches(desc, table_desc):
    return desc == table_desc or (desc.startswith(table_desc + " [") and desc.endswith("]"))


def test_every_component_declares_table_variables_as_the_table_does(declared):
    wrong = sorted({f"{cls}.{name}: units {units!r}, desc {desc!r} (table: {VARIABLES[name].units!r}, "
                    f"{VARIABLES[name].desc!r})"
                    for rows in declared.values() for cls, name, units, desc in rows
                    if name in VARIABLES and (units != VARIABLES[name].units or not _matches(desc, VARIABLES[name].desc))})
    assert not wrong, "component variables that differ from the variable table:\n" + "\n".join(wrong)


def test_the_models_cover_every_component_class(declared):
    seen = {cls for rows in declared.values() for cls, *_ in rows}
    classes = set()
    for info in pkgutil.iter_modules(marsflap.components.__path__):
        module = import_module(f"marsflap.components.{info.name}")
        classes |= {name for name, c in vars(module).items() if inspect.isclass(c) and c.__module__ == module.__name__
                    and issubclass(c, (om.ExplicitComponent, om.ImplicitComponent)) and not name.endswith("Base")}
    assert classes - seen - set(NOT_CHECKED) == set()
    assert set(NOT_CHECKED) <= classes


def test_navier_stokes_verification_inputs_are_the_tables():
    """Its inputs were declared on their own (mass default 1 kg, the table's is 10 g): now from the table,
    defaults included, like its outputs."""
    prob = _setup("marsflap.components.navier_stokes_verification:NavierStokesVerification", {"domain_check": None})
    meta = prob.model.m.get_io_metadata(metadata_keys=["units", "desc", "val"], return_rel_names=True)
    assert set(meta) <= set(VARIABLES) and len(meta) == 19
    np.testing.assert_array_equal(meta["mass"]["val"], np.full(2, VARIABLES["mass"].default))
    for name, m in meta.items():
        assert m["units"] == VARIABLES[name].units and _matches(m["desc"], VARIABLES[name].desc), name


def test_the_description_check_sees_a_wrong_one():
    assert _matches("gross vehicle mass m", VARIABLES["mass"].desc)
    assert _matches("cycle-mean lift coefficient of one wing on 0.5 rho U_ref^2 S [NS]", VARIABLES["CL"].desc)
    assert not _matches("vehicle mass", VARIABLES["mass"].desc)
    assert not _matches("gross vehicle mass m of the vehicle", VARIABLES["mass"].desc)


def test_add_input_takes_units_description_and_default_from_the_table():
    class C(om.ExplicitComponent):
        def setup(self):
            add_input(self, "mass", 3)
            add_input(self, "Phi", 3, 0.5)
            self.add_output("y", val=np.zeros(3))

        def compute(self, inputs, outputs):
            outputs["y"] = inputs["mass"]

    prob = om.Problem(reports=False)
    prob.model.add_subsystem("c", C(), promotes=["*"])
    prob.setup()
    meta = prob.model.c.get_io_metadata(metadata_keys=["units", "desc", "val"], return_rel_names=True)
    assert meta["mass"]["units"] == "kg" and meta["mass"]["desc"] == VARIABLES["mass"].desc
    np.testing.assert_array_equal(meta["mass"]["val"], np.full(3, VARIABLES["mass"].default))
    assert meta["Phi"]["units"] == "rad"
    with pytest.raises(ValueError, match="R has no default in the variable table"):
        add_input(C(), "R", 1)


def test_report_tables_read_the_table_and_convert_on_a_run_model():
    from marsflap.cli_size import SIZE_KEYS
    from marsflap.explore.doe import INPUT_COLUMNS, POWER_COLUMNS, SIZING_COLUMNS
    from marsflap.explore.sizing import SIZING_OUTPUTS
    from marsflap.groups.hover_vehicle import POWER_REPORT_KEYS
    from marsflap.problems import INPUT_UNITS, solve_hover_vehicle
    for table in (SIZING_OUTPUTS, SIZING_COLUMNS, POWER_COLUMNS, INPUT_COLUMNS):
        assert table == report_units(table)
    for keys in (SIZE_KEYS, POWER_REPORT_KEYS):
        assert keys == report_keys([name for name, _ in keys.values()])
    assert INPUT_UNITS == {n: VARIABLES[n].units for n in INPUT_UNITS}
    assert SIZING_OUTPUTS["Phi"] == "deg" and VARIABLES["Phi"].units == "rad"
    prob = solve_hover_vehicle([0.01, 0.02], 4.0, 0.2, domain_check="ignore")
    phi = prob.get_val("Phi", units="rad")
    for units in (SIZING_OUTPUTS, POWER_COLUMNS, {n: u for n, u in SIZE_KEYS.values()},
                  {n: u for n, u in POWER_REPORT_KEYS.values()}):
        for name, u in units.items():
            assert np.all(np.isfinite(prob.get_val(name, units=u) if u else prob.get_val(name))), name
    np.testing.assert_allclose(prob.get_val("Phi", units=SIZING_OUTPUTS["Phi"]), np.degrees(phi), rtol=1e-12)


@pytest.mark.parametrize("name, value, message", [
    ("mass", 2000.0, r"^mass = 2000 kg \(node 0\) is outside the allowed range \[1e-06, 1000\] kg$"),
    ("aspect_ratio", [4.0, 0.0], r"^aspect_ratio = 0 \(node 1\) is outside the allowed range \(0, 20\]$"),
    ("mach_max", 1.0, r"^mach_max = 1 \(node 0\) is outside the allowed range \(0, 1\)$"),
    ("structure_fraction", 1.0, r"^structure_fraction = 1 \(node 0\) .* \[0, 1\)$"),
    ("m_payload", np.nan, r"^m_payload must be finite; got nan at node 0; the allowed range is \[0, inf\] kg$"),
])
def test_a_bad_value_names_the_variable_its_value_and_the_range(name, value, message):
    with pytest.raises(InputRangeError, match=message) as info:
        check(name, value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, om.AnalysisError)
    check(name, VARIABLES[name].default if VARIABLES[name].default is not None else 0.5)
