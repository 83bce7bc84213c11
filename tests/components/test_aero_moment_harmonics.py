"""AeroMomentHarmonics: the phase model of the shipped quasi-steady model (POD + networks) in a component."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials
from partials_helpers import run_component

from marsflap.components.aero_moment_harmonics import AeroMomentHarmonics
from marsflap.physics import moment_harmonics as mh
from marsflap.surrogate.network import ModelFileError

X = {"aspect_ratio": np.array([2.5, 4.0, 5.5]), "reduced_frequency": np.array([0.25, 0.4, 0.55]),
     "Re": np.array([300.0, 1500.0, 9000.0])}


def test_partials_central_differences_and_complex_step():
    for method, kw in (("fd", dict(form="central", step=1e-6, step_calc="rel_avg")), ("cs", {})):
        prob = run_component(AeroMomentHarmonics(num_nodes=3, surrogate="quasi-steady"), X,
                             complex_step=method == "cs")
        data = prob.check_partials(method=method, compact_print=True, out_stream=None, **kw)
        assert_check_partials(data, atol=1e-6 if method == "fd" else 1e-10, rtol=1e-5 if method == "fd" else 1e-9)
        assert data and all(len(v) >= 18 for v in data.values())   # 3 series + 3 spreads x 3 inputs


def test_series_reproduce_the_quasi_steady_histories():
    """Against the model it was trained on (low fidelity, but an independent evaluation): the
    predicted flap and pitch moment series are within 2 % of the amplitude of the histories
    evaluated directly, and a_0 of C_L is the quasi-steady <CL>."""
    prob = run_component(AeroMomentHarmonics(num_nodes=3, surrogate="quasi-steady", k_convention="paper"), X,
                         complex_step=False)
    tau = (np.arange(64) + 0.5) / 64
    for i in range(3):
        cf, cp, h = mh.quasi_steady_moment_harmonics(X["aspect_ratio"][i], X["reduced_frequency"][i], X["Re"][i])
        for name, ref in (("CM_flap_harmonics", cf), ("CM_pitch_harmonics", cp)):
            got, want = mh.evaluate(prob.get_val(name)[i], tau), mh.evaluate(ref, tau)
            amp = 0.5 * (want.max() - want.min())
            assert np.sqrt(np.mean((got - want) ** 2)) < 0.02 * amp, (i, name)
        assert prob.get_val("CL_harmonics")[i, 0] == pytest.approx(np.mean(h["CL"]), rel=5e-3)
        assert np.all(prob.get_val("CM_flap_harmonics_std")[i] >= 0)


def test_a_model_without_a_phase_model_is_refused_by_name(tmp_path):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("h", AeroMomentHarmonics(surrogate=str(tmp_path)))
    with pytest.raises(ModelFileError, match="has no phase-resolved networks"):
        prob.setup()


def test_outside_the_training_domain_is_an_error():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("h", AeroMomentHarmonics(num_nodes=1, surrogate="quasi-steady"), promotes=["*"])
    prob.setup()
    prob.set_val("Re", 50.0)
    with pytest.raises(om.AnalysisError, match="Re = 50 outside"):
        prob.run_model()
