"""The recorded NS phase-binned histories, through the Fourier series of physics.axis_power, give back
the recorded positive-part power means: the sign (p_aero = -rate x moment of the air), the phase origin
(bins against the eq. 3-4 waveforms from t = 0) and the normalisation (0.5 rho U_ref^2 S c) agree
between the NS reader and the eq. 16-18 power model."""

from pathlib import Path

import numpy as np
import pytest

from marsflap.campaign.records import read_record
from marsflap.cfd.design import FlappingDesign
from marsflap.physics import moment_harmonics as mh

ROOT = Path(__file__).resolve().parents[2]
RECORDS = [ROOT / "runs/results/resolution_study/AR4_k0.4_Re1225/cases/mesh_extra-fine_Co1_P2.json",
           ROOT / "runs/results/resolution_study/AR6_k0.6_Re100/cases/mesh_extra-fine_Co1_P2.json"]


@pytest.mark.parametrize("path", RECORDS, ids=lambda p: p.parent.parent.name)
def test_histories_reproduce_the_recorded_power_means(path):
    rec = read_record(path)
    binned = rec["histories"]["phase_binned"]
    design = FlappingDesign.from_dict(rec["design"])
    tau = np.arange(2000) / 2000
    _, dphi, _, dalpha = design.kinematics.angles(tau * design.kinematics.period)
    q = 0.5 * design.rho * design.U_ref ** 2 * design.S
    means = rec["means"]["periods-2-n"]
    for name, rate, key in (("CM_flap", dphi, "CP_aero_flap"), ("CM_pitch", dalpha, "CP_aero_pitch")):
        series = mh.harmonics_from_bins(np.asarray(binned[name]), mh.N_HARMONICS_DEFAULT, phase=binned["phase"])
        moment = mh.evaluate(series, tau) * q * design.c
        cp = np.mean(np.maximum(-rate * moment, 0.0)) / (q * design.U_ref)
        assert cp == pytest.approx(means[key], rel=5e-4), name
        # H = 16 holds the histories to a few percent of their amplitude
        assert mh.reconstruction_error(np.asarray(binned[name]), mh.N_HARMONICS_DEFAULT)[0] < 0.03
    assert np.mean(binned["CL"]) == pytest.approx(means["CL"], rel=1e-6)
