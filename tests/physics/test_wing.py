import numpy as np
import pytest
from scipy.integrate import quad

from marsflap.physics import wing


def test_quarter_ellipse_second_moment_radius_is_one_half():
    area, _ = quad(lambda e: np.sqrt(1 - e ** 2), 0, 1)
    second, _ = quad(lambda e: np.sqrt(1 - e ** 2) * e ** 2, 0, 1)
    assert np.sqrt(second / area) == pytest.approx(wing.R2_HAT, rel=1e-10)
    # S = pi c_root R / 4 = c R
    assert area * wing.ROOT_TO_MEAN_CHORD == pytest.approx(1.0)


@pytest.mark.parametrize("k, AR, deg", [(0.2, 4, 35.8), (0.2, 2, 71.6), (0.6, 6, 7.96)])
def test_paper_eq13_amplitudes(k, AR, deg):
    assert np.degrees(wing.flap_amplitude(k, AR, "paper")) == pytest.approx(deg, abs=0.05)


def test_consistent_eq13_gives_back_the_requested_k():
    k, AR, u_ref, R = 0.3, 4.0, 12.0, 0.2
    c = R / AR
    Phi = wing.flap_amplitude(k, AR, "consistent")
    f = wing.flap_frequency(u_ref, Phi, wing.R2_HAT * R)
    assert wing.reduced_frequency(f, c, u_ref) == pytest.approx(k)
    # with the paper's form the actual k is k / r2 = 2 k
    Phi_p = wing.flap_amplitude(k, AR, "paper")
    f_p = wing.flap_frequency(u_ref, Phi_p, wing.R2_HAT * R)
    assert wing.reduced_frequency(f_p, c, u_ref) == pytest.approx(2 * k)


def test_unknown_convention_is_an_error():
    with pytest.raises(ValueError, match="convention 'bogus'"):
        wing.flap_amplitude(0.2, 4, "bogus")


def test_explicit_reynolds_balances_lift_and_weight():
    mass, g, rho, mu, u, AR, CL = 0.01, 3.7, 0.0174, 1.48e-5, 12.25, 4.0, 1.1
    Re = wing.explicit_reynolds(mass, g, rho, mu, u, AR, CL)
    geo = wing.wing_geometry(Re, mu, rho, u, AR)
    assert 2 * wing.wing_lift(rho, u, geo["S"], CL) == pytest.approx(mass * g)


def test_refine_reynolds_guess_converges_to_the_balance_of_a_re_dependent_cl():
    """With <CL> = 1.3 (Re/1000)^0.1 the exact balance is known; two steps shrink the ln Re error
    by the contraction |d ln CL/d ln Re|/2 = 0.05 each."""
    mass, g, rho, mu, u, AR = np.array([0.001, 0.01, 1.0]), 3.7, 0.0174, 1.48e-5, 12.25, 4.0

    def cl(Re):
        return 1.3 * (Re / 1000.0) ** 0.1

    Re0 = wing.explicit_reynolds(mass, g, rho, mu, u, AR, 1.0)
    # exact: Re = Re0 (1/cl(Re))^0.5  =>  Re^1.05 = Re0 (1000^0.1 / 1.3)^0.5
    exact = (Re0 * (1000.0 ** 0.1 / 1.3) ** 0.5) ** (1.0 / 1.05)
    errors = [np.max(np.abs(np.log(wing.refine_reynolds_guess(Re0, cl, 1.0, steps=s) / exact))) for s in range(3)]
    assert errors[0] > 0.1
    assert errors[1] == pytest.approx(0.05 * errors[0], rel=0.05)
    assert errors[2] == pytest.approx(0.05 * errors[1], rel=0.05)


def test_refine_reynolds_guess_keeps_the_explicit_guess_where_the_estimate_is_unusable():
    Re0 = np.array([100.0, 200.0, 300.0])
    Re = wing.refine_reynolds_guess(Re0, lambda Re: np.array([np.nan, -1.0, 1e-12]), 1.0)
    np.testing.assert_allclose(Re, [100.0, 200.0, 300.0 * 4.0])      # NaN, negative kept; factor capped
