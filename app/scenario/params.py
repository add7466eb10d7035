"""Control parameters as frozen dataclasses (SI units; matrices are d×d, world frame; d = 2 for the
planar arms, 3 for a spatial one: then every vector has 3 entries and R(φ) turns about ``axis``).

Built by ``vbic_demo.scenario.preset`` from TOML, or by the web app from its sliders; either
way through ``ControlParams.create``, which refuses a combination the control
law cannot use, naming the key.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import ParameterError
from ..mat2 import FrozenArrays, Mat2, flat, frozen, inv
from ..matn import Z_AXIS, min_sym_eig, rotation
from . import keys
from .law import VBIC, Law
from .whole_arm import WholeArm

KINEMATICS = ("constant_a", "exact")
INJECTIONS = ("eq9", "literal")
COMBINES = ("sum", "nearest")  # how several objects' forces join (``[virtual] combine``)


@dataclass(frozen=True)
class EndpointImpedance(FrozenArrays):
    """Desired end-point impedance, eq. 2 / eq. 9.

    M: M_e, kg (d, d), positive definite
    B: B_e, N s/m (d, d)
    K: K_e, N/m (d, d)
    x_desired_offset: X_d − X(0), m (d,); the equilibrium relative to the initial end-point
    """

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    x_desired_offset: np.ndarray = field(default_factory=lambda: frozen([0.0, 0.0]))


@dataclass(frozen=True)
class AdaptiveGains(FrozenArrays):
    """Adaptive virtual impedance, eqs. 21-23, per axis (T = I).

    zeta:    ζ⁽ⁱ⁾, damping ratio of the closed loop inside the sphere (d,)
    omega_n: ω_n⁽ⁱ⁾, natural frequency inside the sphere, rad/s (d,)
    m_max:   M_max⁽ⁱ⁾, virtual inertia at the sphere's centre, kg (d,)
    """

    zeta: np.ndarray
    omega_n: np.ndarray
    m_max: np.ndarray


@dataclass(frozen=True)
class VirtualImpedance(FrozenArrays):
    """Virtual sphere and impedance between end-point and object, eqs. 6-8.

    r:       sphere radius, m
    M, B, K: M_o, kg; B_o, N s/m; K_o, N/m (d, d), before rotation
    phi_deg: φ, the force is R(φ) (M_o dẌ_o + B_o dẊ_o + K_o dX_o), degrees (Fig. 5)
    axis:    the axis R(φ) turns about in 3-D (d = 3; a planar arm turns about z), any length
    adaptive: eqs. 21-23 replace M, B, K when set
    kinematics: "constant_a" (eq. 14's assumption: dẊ_o = Ẋ_o − Ẋ, dẌ_o = Ẍ_o − Ẍ) or
                "exact" (eq. 8 with a's own derivatives, ``physics.eq8``)
    injection:  "eq9" (τ_o = Jᵀ M_x M_e⁻¹ F_o, so that eq. 9 holds) or "literal" (τ_o = Jᵀ F_o, eq. 10 as printed)
    combine:    several objects (``[[objects]]``): "sum" (F_o = Σ_k F_o,k) or "nearest" (only the nearest's)
    """

    r: float
    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    phi_deg: float = 0.0
    adaptive: AdaptiveGains | None = None
    kinematics: str = "constant_a"
    injection: str = "eq9"
    axis: np.ndarray = field(default_factory=lambda: frozen(Z_AXIS))
    combine: str = "sum"

    @property
    def rotation(self) -> np.ndarray:
        return rotation(math.radians(self.phi_deg), self.M.shape[0], self.axis)


@dataclass(frozen=True, kw_only=True)
class NullSpace:
    """τ_null = (I − Jᵀ J̄ᵀ)(−D_n θ̇ − K_n (θ − θ_0)); leaves eq. 9 untouched. The ``[nullspace]`` table.

    enabled:   False gives the paper's law exactly (τ_null = 0)
    damping:   D_n, N m s/rad
    stiffness: K_n, N m/rad, towards θ_0 (the initial posture)
    """

    enabled: bool = keys.key("bool", True)
    damping: float = keys.key("float", 5.0, lo=0.0, doc="N m s/rad")
    stiffness: float = keys.key("float", 0.0, lo=0.0, doc="N m/rad")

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
    whole_arm: WholeArm = WholeArm()  # link spheres (ref. [15]); off by default
    law: Law = VBIC  # the avoidance law ([law]): the paper's by default; apf/cbf beside it
    # Cached for the 1 ms loop (``mat2`` float tuples): R(φ), R(φ)M_o, R(φ)B_o, R(φ)K_o,
    # M_e, B_e, K_e, M_e⁻¹ and (M_e + R(φ)M_o)⁻¹.
    rot: Mat2 = field(init=False, repr=False, compare=False)
    mo_rot: Mat2 = field(init=False, repr=False, compare=False)
    bo_rot: Mat2 = field(init=False, repr=False, compare=False)
    ko_rot: Mat2 = field(init=False, repr=False, compare=False)
    me: Mat2 = field(init=False, repr=False, compare=False)
    be: Mat2 = field(init=False, repr=False, compare=False)
    ke: Mat2 = field(init=False, repr=False, compare=False)
    me_inv: Mat2 = field(init=False, repr=False, compare=False)
    m_total_inv: Mat2 = field(init=False, repr=False, compare=False)
    # True for the default reading (constant a, eq. 9 injection): the law's lean path.
    plain: bool = field(init=False, repr=False, compare=False)
    # Adaptive mode, eqs. 15-20: T (rows = the common eigenvectors of M_e, B_e, K_e), None when T = I.
    eigvecs: Mat2 | None = field(init=False, repr=False, compare=False)
    # d, the task dimension (2: the cache above holds ``Mat2`` tuples; 3: read-only (3, 3) arrays).
    dim: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check(self.endpoint, self.virtual, self.nullspace)
        if self.law.rho0 is None:  # [law] rho0 absent: the potential reaches as far as the sphere
            object.__setattr__(self, "law", dataclasses.replace(self.law, rho0=self.virtual.r))
        dim = self.endpoint.M.shape[0]
        object.__setattr__(self, "dim", dim)
        object.__setattr__(self, "plain", self.virtual.kinematics == "constant_a" and self.virtual.injection == "eq9")
        t = None if self.virtual.adaptive is None else common_eigenvectors(self.endpoint)
        # d = 2: row-major float tuples (``mat2``), inverted by the adjugate; d = 3: read-only (3, 3) arrays
        store = flat if dim == 2 else frozen
        invert = inv if dim == 2 else (lambda m: frozen(np.linalg.inv(m)))
        object.__setattr__(self, "eigvecs", None if t is None or np.allclose(t, np.eye(dim)) else store(t))
        rot = self.virtual.rotation
        cache = {
            "rot": rot,
            "mo_rot": rot @ self.virtual.M,
            "bo_rot": rot @ self.virtual.B,
            "ko_rot": rot @ self.virtual.K,
            "me": self.endpoint.M,
            "be": self.endpoint.B,
            "ke": self.endpoint.K,
        }
        for name, value in cache.items():
            object.__setattr__(self, name, store(value))
        object.__setattr__(self, "me_inv", invert(self.me))
        m_total = self.endpoint.M + (0.0 if self.virtual.adaptive else rot @ self.virtual.M)
        object.__setattr__(self, "m_total_inv", invert(store(m_total)))


MIN_MASS = 1e-6  # kg: smallest eigenvalue of M_e and of M_e + R(φ) M_o (their inverses are taken every step)
MAX_ENTRY = 1e9  # SI units: largest |entry| of an impedance or gain, so products of two stay finite


def check(endpoint: EndpointImpedance, virtual: VirtualImpedance, nullspace: NullSpace) -> None:
    """Refuse what the control law cannot integrate; one ParameterError naming the key.

    The one validation path of presets, ``--set`` and the GUI (every ``ControlParams`` passes here).
    """
    entries = [
        ("endpoint.M", endpoint.M),
        ("endpoint.B", endpoint.B),
        ("endpoint.K", endpoint.K),
        ("endpoint.Xd", endpoint.x_desired_offset),
        ("virtual.M", virtual.M),
        ("virtual.B", virtual.B),
        ("virtual.K", virtual.K),
    ]
    if virtual.adaptive is not None:
        gains = virtual.adaptive
        entries += [
            ("virtual.adaptive.zeta", gains.zeta),
            ("virtual.adaptive.omega_n", gains.omega_n),
            ("virtual.adaptive.M_max", gains.m_max),
        ]
    dim = np.shape(endpoint.M)[0]
    for key, value in entries:
        if not np.all(np.isfinite(value)):
            raise ParameterError(key, "must be finite")
        if np.any(np.abs(value) > MAX_ENTRY):
            raise ParameterError(key, f"entries must be within +-{MAX_ENTRY:g} (SI units)")
        if np.shape(value) not in ((dim, dim), (dim,)):
            raise ParameterError(key, f"expected {dim} entries per axis (a {dim}-D task), got shape {np.shape(value)}")
    _check_axis(virtual.axis, dim)
    if min_sym_eig(endpoint.M) < MIN_MASS:
        raise ParameterError("endpoint.M", f"M_e must be positive definite, every eigenvalue >= {MIN_MASS:g} kg")
    if not (math.isfinite(virtual.r) and virtual.r > 0.0):
        raise ParameterError("virtual.r", f"radius must be > 0 m, got {virtual.r}")
    if not math.isfinite(virtual.phi_deg):
        raise ParameterError("virtual.phi_deg", "must be finite")
    if virtual.adaptive is not None:
        gains = virtual.adaptive
        if np.any(gains.m_max < 0) or np.any(gains.omega_n <= 0) or np.any(gains.zeta < 0):
            raise ParameterError("virtual.adaptive", "need M_max >= 0, omega_n > 0, zeta >= 0")
        t = common_eigenvectors(endpoint)  # eqs. 15-17; ParameterError when there are none
        # M_o runs from 0 (surface) to Tᵀ diag(M_max) T (centre); the symmetric part's smallest eigenvalue is
        # concave along that segment, so both ends positive means M_e + R(φ) M_o stays invertible.
        rot = virtual.rotation
        if min_sym_eig(endpoint.M + rot @ t.T @ np.diag(gains.m_max) @ t) < MIN_MASS:
            raise ParameterError(
                "virtual.adaptive.M_max",
                "M_e + R(phi) diag(M_max) must be positive definite, "
                f"every eigenvalue >= {MIN_MASS:g} kg (eq. 14 total inertia)",
            )
    else:
        m_total = endpoint.M + virtual.rotation @ virtual.M
        if min_sym_eig(m_total) < MIN_MASS:
            raise ParameterError(
                "virtual.M",
                "M_e + R(phi) M_o must be positive definite, "
                f"every eigenvalue >= {MIN_MASS:g} kg (eq. 14 total inertia)",
            )
    if virtual.kinematics not in KINEMATICS:
        raise ParameterError("virtual.kinematics", f"'{virtual.kinematics}' is not one of {', '.join(KINEMATICS)}")
    if virtual.combine not in COMBINES:
        raise ParameterError("virtual.combine", f"'{virtual.combine}' is not one of {', '.join(COMBINES)}")
    if virtual.injection not in INJECTIONS:
        raise ParameterError("virtual.injection", f"'{virtual.injection}' is not one of {', '.join(INJECTIONS)}")
    if (
        nullspace.damping < 0
        or nullspace.stiffness < 0
        or not (math.isfinite(nullspace.damping) and math.isfinite(nullspace.stiffness))
    ):
        raise ParameterError("nullspace", "damping and stiffness must be finite and >= 0")


def _check_axis(axis: np.ndarray, dim: int) -> None:
    """``virtual.axis``: 3 finite numbers, not all 0; a planar task turns about +z only."""
    if np.shape(axis) != (3,) or not np.all(np.isfinite(axis)) or not np.any(axis):
        raise ParameterError("virtual.axis", f"expected 3 finite numbers, not all 0, got {np.asarray(axis).tolist()}")
    if dim == 2 and (axis[0] != 0.0 or axis[1] != 0.0 or axis[2] <= 0.0):
        raise ParameterError("virtual.axis", "a planar robot turns R(phi) about z only: give [0, 0, 1] or leave it out")


def common_eigenvectors(endpoint: EndpointImpedance) -> np.ndarray:
    """T of eqs. 15-17: M_e = Tᵀ M̃_e T, B_e = Tᵀ B̃_e T, K_e = Tᵀ K̃_e T with M̃_e, B̃_e, K̃_e diagonal.

    T is orthogonal, its rows the common eigenvectors, ordered and signed so that T = I
    for diagonal matrices (row i is the eigenvector nearest axis i, T_ii > 0). Symmetric
    matrices share eigenvectors iff they commute; ParameterError when they do not.
    """
    mats = (("endpoint.M", endpoint.M), ("endpoint.B", endpoint.B), ("endpoint.K", endpoint.K))
    for key, m in mats:
        if not np.allclose(m, m.T, rtol=1e-9, atol=1e-12 * max(1.0, float(np.max(np.abs(m))))):
            raise ParameterError(key, "eqs. 15-17 (adaptive mode) need symmetric M_e, B_e, K_e")
    scale = [max(float(np.max(np.abs(m))), 1e-300) for _, m in mats]
    for (ka, a), sa in zip(mats, scale):
        for (kb, b), sb in zip(mats, scale):
            if np.max(np.abs(a @ b - b @ a)) > 1e-9 * sa * sb:
                raise ParameterError(
                    f"{ka}, {kb}",
                    "M_e, B_e, K_e have no common eigenvectors (eqs. 15-17 need "
                    "M_e = T^T M~ T, B_e = T^T B~ T, K_e = T^T K~ T); they must commute",
                )
    # A generic combination separates any eigenvalue pair that one of the matrices separates.
    combo = sum(m / s * w for (_, m), s, w in zip(mats, scale, (1.0, 0.7316, 0.4142)))
    _, vecs = np.linalg.eigh(0.5 * (combo + combo.T))
    t = vecs.T  # rows: eigenvectors
    order, free = [], list(range(len(t)))
    for axis in range(len(t)):  # row for axis i: the remaining eigenvector with the largest i-th component
        best = max(free, key=lambda row: abs(t[row, axis]))
        order.append(best)
        free.remove(best)
    t = t[order]
    t = t * np.where(np.diag(t) < 0.0, -1.0, 1.0)[:, None]
    return t
