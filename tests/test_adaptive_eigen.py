"""Adaptive impedance with T ≠ I (eqs. 15-23): non-diagonal M_e, B_e, K_e sharing eigenvectors.

M_e = Tᵀ M̃_e T, B_e = Tᵀ B̃_e T, K_e = Tᵀ K̃_e T (15-17), M_o = Tᵀ M̃_o T … (18-20) with the
eigenvalues of eqs. 21-23 per eigen-direction i. Checked in the eigenbasis, built here from T.
"""

import math
import tomllib

import numpy as np
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.physics.impedance import virtual_contact
from vbic_demo.run import runner
from vbic_demo.scenario import preset
from vbic_demo.scenario.resources import presets_dir

ANGLE = math.radians(30.0)
T = np.array([[math.cos(ANGLE), math.sin(ANGLE)], [-math.sin(ANGLE), math.cos(ANGLE)]])  # rows: eigenvectors
ME, BE, KE = np.array([1.0, 2.0]), np.array([20.0, 30.0]), np.array([100.0, 150.0])
ZETA, OMEGA, MMAX, R = np.array([0.8, 1.1]), np.array([9.0, 12.0]), np.array([0.5, 1.5]), 0.3


def full(tilde) -> list:
    return (T.T @ np.diag(tilde) @ T).tolist()


def overrides(**extra):
    return {
        "endpoint.M": full(ME),
        "endpoint.B": full(BE),
        "endpoint.K": full(KE),
        "virtual.r": R,
        "virtual.adaptive.zeta": ZETA.tolist(),
        "virtual.adaptive.omega_n": OMEGA.tolist(),
        "virtual.adaptive.M_max": MMAX.tolist(),
        **extra,
    }


@pytest.fixture(scope="module")
def params():
    return preset.load("fig6", overrides()).cases[0].params


@pytest.mark.parametrize("frac", [0.1, 0.5, 0.9])
def test_virtual_impedance_is_eqs_18_to_23_in_the_eigenbasis(params, frac):
    depth = frac * R
    contact = virtual_contact((0.0, 0.0), ((R - depth) * 0.6, (R - depth) * 0.8), params)
    m_o = depth / R * MMAX  # eq. 23
    b_o = 2.0 * OMEGA * ZETA * (ME + m_o) - BE  # eq. 21
    k_o = OMEGA**2 * (ME + m_o) - KE  # eq. 22
    for got, want in ((contact.M, m_o), (contact.B, b_o), (contact.K, k_o)):
        in_eigenbasis = T @ np.array(got).reshape(2, 2) @ T.T  # T X Tᵀ undoes eqs. 18-20
        np.testing.assert_allclose(in_eigenbasis, np.diag(want), atol=1e-9 * max(1.0, np.max(np.abs(want))))


def test_object_on_an_eigen_direction_pushes_the_end_point_straight_back_to_its_static_balance():
    # Object fixed at d = 0.15 m along eigen-direction 1 (T's second row): the loop decouples in the
    # eigenbasis, the end-point moves along that line only and settles where (eqs. 22-23, per direction)
    # K̃_e x = K̃_o(depth) (x_r − r), x_r = d − x the object's distance, depth = r − x_r.
    e1 = T[1]
    d = 0.15
    raw = tomllib.loads((presets_dir() / "fig6.toml").read_text(encoding="utf-8"))
    raw.update(sweep=[], object={"motion": "step", "position": (d * e1).tolist()})
    r = runner.run_case(preset.from_dict(raw, "fig6 (eigen)", overrides=overrides()).cases[0], duration=2.0)
    xy = np.stack([r.column("x") - r.column("x")[0], r.column("y") - r.column("y")[0]], axis=1)
    along, across = xy @ e1, xy @ T[0]
    assert np.max(np.abs(across)) < 1e-3 * np.max(np.abs(along))

    def residual(x):
        x_r = d - x
        k_o = OMEGA[1] ** 2 * (ME[1] + (R - x_r) / R * MMAX[1]) - KE[1]
        return KE[1] * x - k_o * (x_r - R)

    lo, hi = -0.2, 0.0  # bisection for the static balance
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if residual(lo) * residual(mid) > 0 else (lo, mid)
    assert along[-1] == pytest.approx(lo, abs=2e-4)
    assert lo < -0.01


def test_matrices_without_common_eigenvectors_are_refused_naming_them():
    skew = (np.array([[1.0, 0.0], [0.0, 2.0]])).tolist()  # M_e diagonal, K_e rotated: they do not commute
    with pytest.raises(PresetError, match="no common eigenvectors"):
        preset.load("fig6", overrides(**{"endpoint.M": skew}))
    with pytest.raises(PresetError, match="symmetric"):
        preset.load("fig6", overrides(**{"endpoint.K": [[100.0, 10.0], [0.0, 150.0]]}))


def test_diagonal_matrices_keep_t_equal_to_identity():
    params = preset.load("fig6").cases[0].params
    assert params.eigvecs is None
