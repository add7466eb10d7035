"""Control parameters as frozen dataclasses (SI units; matrices are 2×2, world frame).

Built by ``vbic_demo.scenario.preset`` from TOML, or by the web app from its sliders; either
way through ``ControlParams.create``, which refuses a combination the control
law cannot use, naming the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import ParameterError
from ..mat2 import Mat2, flat, frozen, inv, rotation, sym_eigs


@dataclass(frozen=True)
class EndpointImpedance:
    """Desired end-point impedance, eq. 2 / eq. 9.

    M: M_e, kg (2, 2), positive definite
    B: B_e, N s/m (2, 2)
    K: K_e, N/m (2, 2)
    xd_offset: X_d − X(0), m (2,); the equilibrium relative to the initial end-point
    """

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    xd_offset: np.ndarray = field(default_factory=lambda: frozen([0.0, 0.0]))


@dataclass(frozen=True)
class AdaptiveGains:
    """Adaptive virtual impedance, eqs. 21-23, per axis (T = I).

    zeta:    ζ⁽ⁱ⁾, damping ratio of the closed loop inside the sphere (2,)
    omega_n: ω_n⁽ⁱ⁾, natural frequency inside the sphere, rad/s (2,)
    m_max:   M_max⁽ⁱ⁾, virtual inertia at the sphere's centre, kg (2,)
    """

    zeta: np.ndarray
    omega_n: np.ndarray
    m_max: np.ndarray


@dataclass(frozen=True)
class VirtualImpedance:
    """Virtual sphere and impedance between end-point and object, eqs. 6-8.

    r:       sphere radius, m
    M, B, K: M_o, kg; B_o, N s/m; K_o, N/m (2, 2), before rotation
    phi_deg: φ, the force is R(φ) (M_o dẌ_o + B_o dẊ_o + K_o dX_o), degrees (Fig. 5)
    adaptive: eqs. 21-23 replace M, B, K when set
    """

    r: float
    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    phi_deg: float = 0.0
    adaptive: AdaptiveGains | None = None

    @property
    def rotation(self) -> np.ndarray:
        return rotation(math.radians(self.phi_deg))


@dataclass(frozen=True)
class NullSpace:
    """τ_null = (I − Jᵀ J̄ᵀ)(−D_n θ̇ − K_n (θ − θ_0)); leaves eq. 9 untouched.

    enabled:   False gives the paper's law exactly (τ_null = 0)
    damping:   D_n, N m s/rad
    stiffness: K_n, N m/rad, towards θ_0 (the initial posture)
    """

    enabled: bool = True
    damping: float = 5.0
    stiffness: float = 0.0

    @property
    def active(self) -> bool:
        return self.enabled and (self.damping != 0.0 or self.stiffness != 0.0)


@dataclass(frozen=True)
class ControlParams:
    """Everything the control law reads, plus cached products for the 1 ms loop.

    Construction checks the combination (``check``).
    """

    endpoint: EndpointImpedance
    virtual: VirtualImpedance
    nullspace: NullSpace = NullSpace()
    # Cached for the 1 ms loop (``mat2`` float tuples): R(φ), R(φ)M_o, R(φ)B_o, R(φ)K_o,
    # M_e, B_e, K_e, M_e⁻¹ and (M_e + R(φ)M_o)⁻¹.
    rot: Mat2 = field(init=False, repr=False, compare=False)
    mo: Mat2 = field(init=False, repr=False, compare=False)
    bo: Mat2 = field(init=False, repr=False, compare=False)
    ko: Mat2 = field(init=False, repr=False, compare=False)
    me: Mat2 = field(init=False, repr=False, compare=False)
    be: Mat2 = field(init=False, repr=False, compare=False)
    ke: Mat2 = field(init=False, repr=False, compare=False)
    me_inv: Mat2 = field(init=False, repr=False, compare=False)
    m_total_inv: Mat2 = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check(self.endpoint, self.virtual, self.nullspace)
        rot = self.virtual.rotation
        cache = {
            "rot": rot,
            "mo": rot @ self.virtual.M,
            "bo": rot @ self.virtual.B,
            "ko": rot @ self.virtual.K,
            "me": self.endpoint.M,
            "be": self.endpoint.B,
            "ke": self.endpoint.K,
        }
        for name, value in cache.items():
            object.__setattr__(self, name, flat(value))
        object.__setattr__(self, "me_inv", inv(self.me))
        m_total = self.endpoint.M + (0.0 if self.virtual.adaptive else rot @ self.virtual.M)
        object.__setattr__(self, "m_total_inv", inv(flat(m_total)))


def check(endpoint: EndpointImpedance, virtual: VirtualImpedance, nullspace: NullSpace) -> None:
    """Refuse what the control law cannot integrate; one ParameterError naming the key."""
    for key, value in (
        ("endpoint.M", endpoint.M),
        ("endpoint.B", endpoint.B),
        ("endpoint.K", endpoint.K),
        ("endpoint.Xd", endpoint.xd_offset),
        ("virtual.M", virtual.M),
        ("virtual.B", virtual.B),
        ("virtual.K", virtual.K),
    ):
        if not np.all(np.isfinite(value)):
            raise ParameterError(key, "must be finite")
    if sym_eigs(endpoint.M)[0] <= 0.0:
        raise ParameterError("endpoint.M", "M_e must be positive definite")
    if not (math.isfinite(virtual.r) and virtual.r > 0.0):
        raise ParameterError("virtual.r", f"radius must be > 0 m, got {virtual.r}")
    if not math.isfinite(virtual.phi_deg):
        raise ParameterError("virtual.phi_deg", "must be finite")
    if virtual.adaptive is not None:
        gains = virtual.adaptive
        if np.any(gains.m_max < 0) or np.any(gains.omega_n <= 0) or np.any(gains.zeta < 0):
            raise ParameterError("virtual.adaptive", "need M_max >= 0, omega_n > 0, zeta >= 0")
        if (
            not np.allclose(endpoint.M, np.diag(np.diag(endpoint.M)))
            or not np.allclose(endpoint.B, np.diag(np.diag(endpoint.B)))
            or not np.allclose(endpoint.K, np.diag(np.diag(endpoint.K)))
        ):
            raise ParameterError("virtual.adaptive", "eqs. 21-23 here need diagonal M_e, B_e, K_e (T = I)")
        # M_o runs from 0 (surface) to diag(M_max) (centre); the symmetric part's smallest eigenvalue is
        # concave along that segment, so both ends positive means M_e + R(φ) M_o stays invertible.
        rot = rotation(math.radians(virtual.phi_deg))
        if sym_eigs(endpoint.M + rot @ np.diag(gains.m_max))[0] <= 1e-9:
            raise ParameterError(
                "virtual.adaptive.M_max", "M_e + R(phi) diag(M_max) must be positive definite (eq. 14 total inertia)"
            )
    else:
        m_total = endpoint.M + rotation(math.radians(virtual.phi_deg)) @ virtual.M
        if sym_eigs(m_total)[0] <= 1e-9:
            raise ParameterError("virtual.M", "M_e + R(phi) M_o must be positive definite (eq. 14 total inertia)")
    if (
        nullspace.damping < 0
        or nullspace.stiffness < 0
        or not (math.isfinite(nullspace.damping) and math.isfinite(nullspace.stiffness))
    ):
        raise ParameterError("nullspace", "damping and stiffness must be finite and >= 0")
