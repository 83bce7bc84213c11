"""Li & Nabawy (2022) kinematics (LiNabawyKinematics) and Ellington's beta planform (BetaPlanform,
marsflap.physics.wing.beta_chord_distribution): amplitude, rotation timing, symmetry, mean speed,
planform area and r2 of the continuous and the meshed planform, and unchanged default identities."""

import dataclasses
import math

import numpy as np
import pytest

from marsflap.cfd.mesh_layout import mesh_layout
from marsflap.cfd.settings import LEVELS
from marsflap.cfd.design import BetaPlanform, FlappingDesign, design_from_sizing
from marsflap.cfd.wing_kinematics import InsectKinematics, LiNabawyKinematics
from marsflap.physics.wing import beta_chord_distribution, beta_planform_parameters


@pytest.fixture
def kin():
    return LiNabawyKinematics(f=1.0, Phi=math.radians(160.0), alpha_m=math.radians(45.0),
                              rotation_fraction=0.25)


def test_stroke_amplitude_and_their_rate(kin):
    t = np.linspace(0.0, 2.0, 40001)
    phi, dphi, _, _ = kin.angles(t)
    assert math.degrees(phi.max() - phi.min()) == pytest.approx(160.0, abs=1e-9)
    assert phi[0] == pytest.approx(kin.phi0()) == pytest.approx(0.5 * kin.Phi)
    # their flapping_angular_velocity_amplitude = 391.06 f deg/s (flapping_benchmark_3d_wing_motions.py)
    assert math.degrees(kin.stroke_rate_amplitude) == pytest.approx(391.06, rel=1e-4)
    assert math.degrees(np.abs(dphi).max()) == pytest.approx(math.degrees(kin.stroke_rate_amplitude), rel=1e-9)


def test_mean_speed_is_the_reference(kin):
    """The mean |dphi/dt| R2 over a period is U = 2 Phi f R2 (their normalisation)."""
    t = np.linspace(0.0, 1.0, 200001)
    _, dphi, _, _ = kin.angles(t)
    assert np.trapezoid(np.abs(dphi), t) * 0.1 == pytest.approx(kin.reference_speed(0.1), rel=1e-8)


def test_rates_are_the_derivatives(kin):
    t, h = np.linspace(0.003, 2.997, 997), 1e-6
    p1, _, a1, _ = kin.angles(t + h)
    p0, _, a0, _ = kin.angles(t - h)
    _, dphi, _, dal = kin.angles(t)
    assert np.allclose((p1 - p0) / (2 * h), dphi, atol=1e-6)
    assert np.allclose((a1 - a0) / (2 * h), dal, atol=1e-5)


def test_rotation_timing_and_speed_profile(kin):
    """Pitch +-45 deg held between flips of 25 % of the cycle centred on reversal; the stroke speed
    is constant outside the 0.25 T around each reversal, and passes zero at reversal."""
    t = np.linspace(0.0, 1.0, 8001)
    _, dphi, alpha, dalpha = kin.angles(t)
    s = np.minimum.reduce([np.abs(t - r) for r in (0.0, 0.5, 1.0)])   # time to the nearest reversal
    mid = s > 0.125 + 1e-9
    assert np.allclose(np.abs(np.degrees(alpha[mid])), 45.0) and np.all(dalpha[mid] == 0.0)
    assert np.allclose(np.abs(dphi[mid]), kin.stroke_rate_amplitude)
    assert np.all(np.abs(dalpha[s < 0.125 - 1e-9]) > 0.0)
    assert alpha[0] == 0.0 and dphi[0] == pytest.approx(0.0, abs=1e-12)
    assert math.degrees(dalpha[0]) == pytest.approx(720.0)       # their 360 f / (2 * 0.25) deg/s
    # lift in both half-strokes: alpha > 0 while phi decreases
    assert np.all(alpha[(t > 0.13) & (t < 0.37)] > 0) and np.all(dphi[(t > 0.13) & (t < 0.37)] < 0)


def test_half_strokes_are_mirror_images(kin):
    t = np.linspace(0.0, 0.5, 501)
    p, dp, a, da = kin.angles(t)
    q, dq, b, db = kin.angles(t + 0.5)
    assert np.allclose(q, -p) and np.allclose(dq, -dp) and np.allclose(b, -a) and np.allclose(db, -da)
    # symmetric about mid-stroke
    p2, _, a2, _ = kin.angles(0.5 - t)
    assert np.allclose(p2, -p, atol=1e-12) and np.allclose(a2, a, atol=1e-12)


def test_pitch_equals_insect_kinematics(kin):
    ins = InsectKinematics(f=1.0, Phi=kin.Phi, alpha_m=kin.alpha_m, rotation_fraction=0.25)
    t = np.linspace(0.0, 3.0, 3001)
    assert np.allclose(kin.angles(t)[2], ins.angles(t)[2]) and np.allclose(kin.angles(t)[3], ins.angles(t)[3])


def test_bad_ramp_fraction_is_named():
    with pytest.raises(ValueError, match="stroke_ramp_fraction"):
        LiNabawyKinematics(f=1.0, Phi=2.0, alpha_m=0.7, rotation_fraction=0.25, stroke_ramp_fraction=0.6)


def test_beta_distribution_moments():
    p, q = beta_planform_parameters(0.5, math.sqrt(5.0 / 16.0))
    assert p == pytest.approx(1.5) and q == pytest.approx(1.5)        # the ellipse
    eta = np.linspace(0.0, 1.0, 400001)
    for r1, r2 in ((0.5, 0.559), (0.4, 0.4755), (0.6, 0.6381)):
        c = beta_chord_distribution(eta, r1, r2)
        assert np.trapezoid(c, eta) == pytest.approx(1.0, abs=1e-4)
        assert np.trapezoid(c * eta, eta) == pytest.approx(r1, abs=1e-4)
        assert math.sqrt(np.trapezoid(c * eta ** 2, eta)) == pytest.approx(r2, abs=1e-4)
    with pytest.raises(ValueError, match=r"r2_hat = 0.4 is outside the allowed range"):
        beta_planform_parameters(0.5, 0.4)
    with pytest.raises(ValueError, match=r"r1_hat = 1.2 is outside the allowed range \(0, 1\)"):
        beta_planform_parameters(1.2, 0.5)


def _design(ar=3.0):
    kin = LiNabawyKinematics(f=1.0, Phi=math.radians(160.0), alpha_m=math.radians(45.0), rotation_fraction=0.25)
    pl = BetaPlanform(r1_hat=0.5, r2_hat=0.559, pitch_axis_fraction=0.25)
    c = 0.06
    u = kin.reference_speed(pl.r2_hat * ar * c)
    return FlappingDesign(c=c, R=ar * c, rho=1.0, mu=u * c / 100.0, U_ref=u, kinematics=kin, planform=pl)


@pytest.mark.parametrize("level", ["tiny", "medium", "baseline"])
def test_meshed_beta_planform_keeps_area_and_r2(level):
    d = _design()
    lay = mesh_layout(d, LEVELS[level])
    y = np.array([0.5 * (a + b) for a, b, _ in lay.strips])
    ch = np.array([c for *_, c in lay.strips])
    area = np.sum(ch) * lay.h
    assert area == pytest.approx(lay.meshed_area) and area == pytest.approx(d.S, rel=0.02)
    assert math.sqrt(np.sum(ch * y ** 2) * lay.h / area) / d.R == pytest.approx(0.559, abs=0.003)
    # leading edge on the grid, about a quarter chord ahead of the axis
    xle = np.array(lay.strip_x_le)
    assert np.allclose(np.round(xle / lay.h), xle / lay.h)
    assert np.all(np.abs(xle - 0.25 * ch) <= 0.5 * lay.h + 1e-12)
    assert d.R2 == pytest.approx(0.559 * d.R) and d.Re == pytest.approx(100.0)


def test_beta_design_round_trips_and_refuses_edge_refinement():
    d = _design()
    back = FlappingDesign.from_dict(d.to_dict())
    assert back.planform == d.planform and back.kinematics == d.kinematics and back.key() == d.key()
    with pytest.raises(ValueError, match="supports the quarter-elliptic planform only"):
        mesh_layout(d, LEVELS["tiny"], "edges")


def test_default_designs_keep_their_identity():
    """The planform option leaves every earlier design's dict, key and layout unchanged."""
    d = design_from_sizing(0.05, 0.2, 20.0, 0.6, 0.02, 1.5e-5, 20.0)
    assert "planform" not in d.to_dict() and d.planform is None
    assert d.chord_extent == (-d.c_root, 0.0)
    same = dataclasses.replace(d)
    assert same.key() == d.key()
    lay = mesh_layout(d, LEVELS["tiny"])
    assert lay.strip_x_le == []
