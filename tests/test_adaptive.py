"""Adaptive virtual impedance, eqs. 21-23 (T = I), per axis i:

B_o = 2 ω_n ζ (M_e + M_o) − B_e (21),  K_o = ω_n² (M_e + M_o) − K_e (22),  M_o = depth / r · M_max (23)
depth = |dX_o| = r − |X_o − X| inside the sphere; everything 0 outside.
"""

import math

import pytest

from vbic_demo.physics.impedance import adaptive_impedance, virtual_contact
from vbic_demo.scenario import preset

# A deliberately uneven set (different per axis) on top of Fig. 6's file.
ME, BE, KE = (1.0, 2.0), (20.0, 30.0), (100.0, 150.0)
ZETA, OMEGA, MMAX, R = (0.7, 1.2), (8.0, 12.0), (0.5, 1.5), 0.3


@pytest.fixture(scope="module")
def params():
    overrides = {
        "endpoint.M": list(ME),
        "endpoint.B": list(BE),
        "endpoint.K": list(KE),
        "virtual.r": R,
        "virtual.adaptive.zeta": list(ZETA),
        "virtual.adaptive.omega_n": list(OMEGA),
        "virtual.adaptive.M_max": list(MMAX),
    }
    return preset.load("fig6", overrides).cases[0].params


def expected(depth: float, i: int) -> tuple[float, float, float]:
    m_o = depth / R * MMAX[i]  # eq. 23
    b_o = 2.0 * OMEGA[i] * ZETA[i] * (ME[i] + m_o) - BE[i]  # eq. 21
    k_o = OMEGA[i] ** 2 * (ME[i] + m_o) - KE[i]  # eq. 22
    return m_o, b_o, k_o


def diag(m) -> tuple[float, float]:
    return m[0], m[3]


def test_zero_inertia_at_the_surface(params):
    # Exactly on the surface the object is not inside: no virtual impedance at all.
    on_surface = virtual_contact((0.0, 0.0), (0.0, R), params)  # |X_r| = r exactly
    assert not on_surface.inside
    assert on_surface.M == on_surface.B == on_surface.K == (0.0, 0.0, 0.0, 0.0)
    m, _, _ = adaptive_impedance(0.0, params)
    assert diag(m) == (0.0, 0.0)


def test_full_inertia_at_the_centre(params):
    centre = virtual_contact((0.1, -0.2), (0.1, -0.2), params)
    assert centre.inside
    assert centre.dx_o == (0.0, 0.0)  # a = 0 at the centre (eq. 7)
    assert diag(centre.M) == pytest.approx(MMAX, rel=1e-12)


@pytest.mark.parametrize("frac", [0.05, 0.3, 0.5, 0.77, 0.99])
def test_impedance_inside_follows_eqs_21_to_23(params, frac):
    dist = R * (1.0 - frac)  # depth = r − |X_r| = frac · r, along a skew direction
    angle = 0.7
    contact = virtual_contact((0.0, 0.0), (dist * math.cos(angle), dist * math.sin(angle)), params)
    assert contact.inside
    assert contact.depth == pytest.approx(frac * R, rel=1e-12)
    for i, (m, b, k) in enumerate(zip(diag(contact.M), diag(contact.B), diag(contact.K))):
        assert (m, b, k) == pytest.approx(expected(frac * R, i), rel=1e-12, abs=1e-12)
    assert contact.M[1] == contact.M[2] == 0.0  # φ = 0: diagonal
