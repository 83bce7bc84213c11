"""Case writer: layout, planform, motion table, bad input, case identity (no OpenFOAM needed)."""

import json
import math

import numpy as np
import pytest
from foamlib import FoamFile

from marsflap.physics import waveforms
from marsflap.cfd.case import CASE_FILE, write_case
from marsflap.cfd.dictionaries import motion_table
from marsflap.cfd.mesh_layout import mesh_layout
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.cfd.design import FlappingDesign, design_from_sizing


def paper_like(AR=4.0, Re=857.0, Phi_deg=35.8):
    rho, mu, u_ref = 0.017395, 1.4852e-5, 12.25
    c = mu * Re / (rho * u_ref)
    R = AR * c
    Phi = math.radians(Phi_deg)
    f = u_ref / (2 * math.pi * Phi * 0.5 * R)
    return design_from_sizing(c, R, f, Phi, rho, mu, u_ref, mass=0.01, g=3.7265)


def test_layout_grid_planes_and_area():
    d = paper_like()
    for name in ("tiny", "coarse", "baseline"):
        lay = mesh_layout(d, LEVELS[name])
        assert lay.h == pytest.approx(d.c / LEVELS[name].cells_per_chord)
        lo, hi = np.array(lay.domain[0]), np.array(lay.domain[1])
        # x = y = z = 0 are grid planes of the background block
        assert np.allclose(np.round(-lo / lay.h0) * lay.h0, -lo)
        assert np.allclose((hi - lo) / lay.h0, np.round((hi - lo) / lay.h0))
        # boxes nested, finest box contains the wing
        boxes = [(np.array(a), np.array(b)) for a, b in lay.boxes]
        for (a0, b0), (a1, b1) in zip(boxes[:-1], boxes[1:]):
            assert np.all(a0 <= a1) and np.all(b0 >= b1)
        assert boxes[-1][0][0] < -d.c_root and boxes[-1][1][1] > d.R
        # staircase keeps the planform area within one cell row
        assert abs(lay.meshed_area - d.S) < d.R * lay.h
        # every strip lies inside the span and no chord exceeds the root chord
        assert all(0 <= y0 < y1 <= d.R + 1e-12 and ch <= d.c_root + lay.h for y0, y1, ch in lay.strips)


def test_motion_table_identity_at_start_and_matches_waveforms():
    d = paper_like()
    st = RunSettings(level="tiny", n_periods=2)
    t, rx, ry = motion_table(d, st)
    assert rx[0] == 0.0 and ry[0] == 0.0
    phi, _, _ = waveforms.flap_angle(t, d.f, d.kinematics.Phi)
    alpha, _, _ = waveforms.pitch_angle(t, d.f)
    assert np.allclose(rx, np.degrees(phi - d.kinematics.Phi), atol=1e-9)
    assert np.allclose(ry, np.degrees(alpha))
    assert t[-1] == pytest.approx(3 * d.period)
    assert rx.min() == pytest.approx(-2 * math.degrees(d.kinematics.Phi), rel=1e-6)


def test_write_case_files_readable(tmp_path):
    d = paper_like()
    meta = write_case(d, tmp_path / "case", RunSettings(level="tiny", n_periods=2), n_procs=2)
    case = tmp_path / "case"
    for rel in ("system/blockMeshDict", "system/controlDict", "system/fvSchemes",
                "system/fvSolution", "system/createBafflesDict", "system/topoSetDict.wing",
                "constant/dynamicMeshDict", "constant/transportProperties", "constant/motion.dat",
                "0.orig/U", "0.orig/p", CASE_FILE):
        assert (case / rel).is_file(), rel
    cd = FoamFile(case / "system" / "controlDict")
    assert cd["endTime"] == pytest.approx(2 * d.period)
    assert cd["functions"]["forces"]["rhoInf"] == pytest.approx(d.rho)
    tp = FoamFile(case / "constant" / "transportProperties")
    assert float(tp["nu"].value) == pytest.approx(d.nu)
    dp = FoamFile(case / "system" / "decomposeParDict")
    assert dp["numberOfSubdomains"] == 2 and dp["method"] == "simple"
    assert json.loads((case / CASE_FILE).read_text())["identity"] == meta["identity"]


def test_extension_changes_identity_only_when_used():
    plain = RunSettings(level="tiny", n_periods=2).identity()
    assert "extend_to" not in plain and "cycle_tolerance" not in plain
    ext = RunSettings(level="tiny", n_periods=2, extend_to=6).identity()
    assert ext["extend_to"] == 6 and ext != plain


def test_domain_scale_moves_the_far_field_and_is_in_the_identity_only_when_used():
    d = paper_like()
    assert "domain_scale" not in RunSettings(level="tiny").identity()
    wide = RunSettings(level="tiny", domain_scale=2.0)
    assert wide.identity()["domain_scale"] == 2.0
    assert d.case_name(wide.identity()) != d.case_name(RunSettings(level="tiny").identity())
    near, far = mesh_layout(d, LEVELS["medium"]), mesh_layout(d, LEVELS["medium"], domain_scale=2.0)
    assert far.boxes == near.boxes and far.strips == near.strips and far.h0 == near.h0
    # the far field is twice as far beyond the wing's bounding box [-c_root, 0] x [0, R] x [0, 0]
    gap = lambda lay: -lay.domain[0][2]
    assert gap(far) == pytest.approx(2.0 * gap(near), abs=near.h0)
    assert far.cells > near.cells


def test_case_identity_and_refusal(tmp_path):
    d = paper_like()
    st = RunSettings(level="tiny", n_periods=2)
    a = write_case(d, tmp_path / "c", st)
    again = write_case(d, tmp_path / "c", st)       # same case: left alone
    assert again["identity"] == a["identity"]
    with pytest.raises(FileExistsError, match="holds a different case"):
        write_case(paper_like(Re=900.0), tmp_path / "c", st)
    assert d.case_name(st.identity()) != paper_like(Re=900.0).case_name(st.identity())
    assert d.case_name(st.identity()) != d.case_name(RunSettings(level="coarse").identity())
    assert d.case_name(st.identity()) == paper_like().case_name(st.identity())


@pytest.mark.parametrize("kw, match", [
    ({"AR": 12.0}, r"aspect_ratio .* = 12(\.0*\d*)? .*outside the allowed range \[1.5, 8\]"),
    ({"AR": 1.0}, r"aspect_ratio"),
    ({"Re": 20000.0}, r"Re .*= 20000 .*outside the allowed range \[10, 15000\]"),
    ({"Phi_deg": 120.0}, r"Phi = 2.0943951\d* rad .*outside"),
])
def test_unsupported_design_names_variable_and_case(tmp_path, kw, match):
    with pytest.raises(ValueError, match=match) as info:
        write_case(paper_like(**kw), tmp_path / "bad", RunSettings(level="tiny"))
    assert str(tmp_path / "bad") in str(info.value)
    assert not (tmp_path / "bad" / CASE_FILE).exists()


@pytest.mark.parametrize("kw, match", [
    ({"level": "huge"}, "resolution level 'huge' is unknown"),
    ({"n_periods": 0}, r"n_periods = 0 is outside"),
    ({"max_courant": 50.0}, r"max_courant = 50 is outside"),
    ({"steps_per_period": 5}, r"steps_per_period = 5 is outside"),
    ({"n_periods": 3, "extend_to": 2}, r"extend_to = 2 must be an integer in \[n_periods, 50\]"),
    ({"extend_to": 6, "cycle_tolerance": 0.0}, r"cycle_tolerance = 0 is outside"),
    ({"domain_scale": 0.5}, r"domain_scale = 0.5 is outside the allowed range \[1, 8\]"),
])
def test_bad_settings(tmp_path, kw, match):
    with pytest.raises(ValueError, match=match):
        write_case(paper_like(), tmp_path / "c", RunSettings(**kw))


def test_design_round_trip_and_derived():
    d = paper_like()
    e = FlappingDesign.from_dict(json.loads(json.dumps(d.to_dict())))
    assert e == d
    assert d.S == pytest.approx(d.c * d.R)
    assert d.Re == pytest.approx(857.0)
    # paper convention: the actual reduced frequency is k/r2 = 2k (Pohly et al. 2021, eq. 13 with r2 = R/2)
    k = 1.0 / (2 * math.radians(35.8) * 4.0)
    assert d.reduced_frequency_actual == pytest.approx(2 * k, rel=1e-9)


def test_revolving_kinematics_rates_and_start():
    from marsflap.cfd.wing_kinematics import RevolvingKinematics

    k = RevolvingKinematics(omega=2.0, alpha=-math.pi / 4, t_acc=0.3, sweep=math.radians(270),
                            t_pitch=0.1)
    t = np.linspace(0, k.period, 20001)
    phi, dphi, alpha, dalpha = k.angles(t)
    assert phi[0] == 0 and alpha[0] == 0                 # identity at t = 0
    assert phi[-1] == pytest.approx(math.radians(270), rel=1e-9)
    assert np.allclose(np.gradient(phi, t)[1:-1], dphi[1:-1], atol=2e-3)
    # atol: the rate has a corner at t_pitch (the centred difference straddles it)
    assert np.allclose(np.gradient(alpha, t)[1:-1], dalpha[1:-1], atol=1e-2)
    assert np.all(alpha[t >= 0.1] == -math.pi / 4) and np.all(dphi[t > 0.4] == 2.0)


def test_recorded_level_reads_the_resolution_studys_choice(tmp_path):
    from marsflap.cfd.settings import recorded_level
    assert recorded_level(tmp_path / "none.json") == RunSettings().level
    (tmp_path / "s.json").write_text('{"chosen_level": "coarse"}')
    assert recorded_level(tmp_path / "s.json") == "coarse"
    (tmp_path / "bad.json").write_text('{"chosen_level": "enormous"}')
    with pytest.raises(ValueError, match="chosen_level 'enormous' is unknown"):
        recorded_level(tmp_path / "bad.json")


def insect(**kw):
    from marsflap.cfd.wing_kinematics import InsectKinematics
    args = dict(f=2.0, Phi=math.radians(150), alpha_m=math.radians(40), rotation_fraction=0.2)
    args.update(kw)
    return InsectKinematics(**args)


def test_insect_kinematics_angles_rates_and_timing():
    """Wu & Sun (2004) kinematics: SHF translation of full amplitude Phi, constant mid-stroke
    angle of attack, flips of 20 % of the period centred on the stroke reversals."""
    k = insect()
    T = k.period
    t = np.linspace(0.0, 2 * T, 40001)
    phi, dphi, alpha, dalpha = k.angles(t)
    A = math.radians(50)                                     # pitch from the vertical, 90 - 40 deg
    assert phi[0] == pytest.approx(k.phi0()) and alpha[0] == pytest.approx(0.0, abs=1e-12)
    assert phi.max() - phi.min() == pytest.approx(math.radians(150), rel=1e-9)
    assert np.allclose(np.gradient(phi, t)[1:-1], dphi[1:-1], atol=1e-3)
    assert np.allclose(np.gradient(alpha, t)[1:-1], dalpha[1:-1], atol=2e-3)
    # mean speed at R2 over a stroke is U = 2 Phi f R2 (the publication's reference velocity)
    R2 = 0.15
    assert np.trapezoid(np.abs(dphi) * R2, t) / (2 * T) == pytest.approx(k.reference_speed(R2), rel=1e-6)
    # constant angle outside the flips (|t - reversal| > 0.1 T), +A on the first half-stroke
    s = np.mod(t + T / 4, T / 2) - T / 4
    mid = np.abs(s) > 0.1 * T + 1e-9
    assert np.allclose(np.abs(alpha[mid]), A) and np.all(dalpha[mid] == 0.0)
    assert np.all(alpha[mid & (t > 0) & (t < T / 2)] > 0)      # alpha > 0 while phi decreases
    assert np.all(alpha[mid & (t > T / 2) & (t < T)] < 0)
    # peak flip rate omega0 = 4 A / dt_r at the reversal, as eq. 2 of Wu & Sun (2004)
    assert np.max(np.abs(dalpha)) == pytest.approx(4 * A / (0.2 * T), rel=1e-4)
    # the same sign convention as the paper's eq. 3-4 kinematics
    from marsflap.cfd.wing_kinematics import PaperKinematics
    p = PaperKinematics(f=2.0, Phi=math.radians(75))
    tq = np.array([0.25 * T, 0.75 * T])
    assert np.all(np.sign(k.angles(tq)[2]) == np.sign(p.angles(tq)[2]))


def test_insect_design_round_trip_and_bad_input(tmp_path):
    k = insect()
    d = FlappingDesign(c=0.1, R=0.3, rho=1.0, mu=1e-3, U_ref=k.reference_speed(0.15), kinematics=k,
                       mass=1.0, g=1.0)
    assert FlappingDesign.from_dict(json.loads(json.dumps(d.to_dict()))) == d
    assert d.case_name().startswith("AR3.00_Re") and "Phi150.00" in d.case_name()
    t, rx, ry = motion_table(d, RunSettings(n_periods=2))
    assert rx[0] == 0 and ry[0] == pytest.approx(0.0, abs=1e-9)   # identity at t = 0
    with pytest.raises(ValueError, match=r"rotation_fraction = 0.6 .*outside the allowed range \(0, 0.5\]"):
        insect(rotation_fraction=0.6)
    with pytest.raises(ValueError, match=r"alpha_m \(mid-stroke angle of attack\) = 2"):
        insect(alpha_m=2.0)
