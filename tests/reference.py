"""Independent reference formulas for the tests (never the app's own code).

The robot data are docs/design.md §3's table (the paper's Sec. IV and Table 1), typed
in again here; the formulas are the textbook ones for a planar serial arm
whose joint axes are all along z, and the paper's eqs. 8-9, 14.
"""

from __future__ import annotations

import math

import numpy as np

# docs/design.md §3 / paper Sec. IV (planar4) and Table 1 (kobelco3).
# L: link length (m), m: mass (kg), c: CoM distance from the link's joint (m),
# I: inertia about the CoM (kg m^2), D: viscous joint friction (N m s/rad).
ROBOTS = {
    "planar4": dict(
        L=[0.4, 0.4, 0.4, 0.4],
        m=[3.75, 3.75, 3.75, 3.75],
        c=[0.2, 0.2, 0.2, 0.2],
        I=[0.8, 0.8, 0.8, 0.8],
        D=[0.0, 0.0, 0.0, 0.0],
    ),
    "kobelco3": dict(
        L=[0.25, 0.25, 0.125],
        m=[20.8, 13.2, 8.84],
        c=[0.064, 0.065, 0.031],
        I=[0.334, 0.196, 0.0851],
        D=[2.69, 1.88, 0.0634],
    ),
}


def _frames(q, L):
    """Unit vectors of each link (cumulative angle) and the joint positions p_1..p_n."""
    phi = np.cumsum(q)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    ends = np.cumsum(np.asarray(L)[:, None] * u, axis=0)
    joints = np.vstack([np.zeros(2), ends[:-1]])
    return u, joints, ends[-1]


def tip(q, robot: str) -> np.ndarray:
    """X(θ) = Σ_k L_k [cos φ_k, sin φ_k], φ_k = θ_1 + … + θ_k."""
    return _frames(q, ROBOTS[robot]["L"])[2]


def mass_matrix(q, robot: str) -> np.ndarray:
    """M(θ) = Σ_k m_k J_vkᵀ J_vk + I_k J_ωkᵀ J_ωk, J_vk col i = ẑ × (c_k − p_i), J_ωk col i = 1 (i ≤ k)."""
    data = ROBOTS[robot]
    n = len(q)
    u, joints, _ = _frames(q, data["L"])
    M = np.zeros((n, n))
    for k in range(n):
        c_k = joints[k] + data["c"][k] * u[k]
        jv = np.zeros((2, n))
        jw = np.zeros(n)
        for i in range(k + 1):
            d = c_k - joints[i]
            jv[:, i] = (-d[1], d[0])  # ẑ × d
            jw[i] = 1.0
        M += data["m"][k] * jv.T @ jv + data["I"][k] * np.outer(jw, jw)
    return M


def kinetic_energy(q, v, robot: str) -> float:
    """T = ½ θ̇ᵀ M(θ) θ̇."""
    return 0.5 * float(v @ mass_matrix(q, robot) @ v)


def bias_torque(q, v, robot: str, eps: float = 1e-6) -> np.ndarray:
    """h(θ, θ̇) of eq. 1 from Lagrange: h_i = Σ_jk (∂_k M_ij − ½ ∂_i M_jk) θ̇_j θ̇_k + D_i θ̇_i.

    ∂M/∂θ by central differences of the closed-form M (no gravity: horizontal plane).
    """
    n = len(q)
    dM = np.empty((n, n, n))  # dM[k] = ∂M/∂θ_k
    for k in range(n):
        e = np.zeros(n)
        e[k] = eps
        dM[k] = (mass_matrix(q + e, robot) - mass_matrix(q - e, robot)) / (2 * eps)
    coriolis = np.einsum("kij,j,k->i", dM, v, v) - 0.5 * np.einsum("ijk,j,k->i", dM, v, v)
    return coriolis + np.asarray(ROBOTS[robot]["D"]) * v


def step_response(t: np.ndarray, M: float, B: float, K: float, final: float) -> np.ndarray:
    """x(t) of M ẍ + B ẋ + K x = K·final, x(0) = ẋ(0) = 0 (eq. 14 with a step input).

    x = final · (1 + (s₂ e^{s₁t} − s₁ e^{s₂t}) / (s₁ − s₂)), s₁,₂ the roots of M s² + B s + K
    (complex for ζ < 1; the formula is real-valued either way); at ζ = 1 (s₁ = s₂ = −ω_n)
    x = final · (1 − e^{−ω_n t} (1 + ω_n t)).
    """
    disc = complex(B * B - 4.0 * M * K)
    if abs(disc) <= 1e-12 * B * B:
        w = B / (2.0 * M)
        return final * (1.0 - np.exp(-w * t) * (1.0 + w * t))
    s1 = (-B + disc**0.5) / (2.0 * M)
    s2 = (-B - disc**0.5) / (2.0 * M)
    return final * (1.0 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)).real


def zeta_omega(M: float, B: float, K: float) -> tuple[float, float]:
    """Eq. 14 per axis: ζ = B / (2√(KM)), ω_n = √(K/M)."""
    return B / (2.0 * math.sqrt(K * M)), math.sqrt(K / M)


def endpoint_error(result) -> float:
    """max_t |X − X_v| (Fig. 9b), m."""
    return float(np.max(np.hypot(result.column("x") - result.column("xv"), result.column("y") - result.column("yv"))))


def peak_displacement(result) -> float:
    """max_t |X(t) − X(0)|, m."""
    x, y = result.column("x"), result.column("y")
    return float(np.max(np.hypot(x - x[0], y - y[0])))


def jacobian(q, robot: str) -> np.ndarray:
    """J = ∂X/∂θ: column i = Σ_{k ≥ i} L_k [−sin φ_k, cos φ_k]."""
    L = np.asarray(ROBOTS[robot]["L"])
    u = _frames(q, L)[0]
    cols = L[:, None] * np.stack([-u[:, 1], u[:, 0]], axis=1)  # each link's contribution
    return np.cumsum(cols[::-1], axis=0)[::-1].T


def eq8_rates(x_r, xd_r, xdd_r, r: float):
    """Eq. 8 with a = X_r/|X_r| differentiated (docs/design.md §2, "exact"), in numpy:

    Q = I − (r/ρ)(I − a aᵀ), ȧ = (I − a aᵀ) Ẋ_r / ρ, ρ̇ = a·Ẋ_r,
    c = (r/ρ)(2 ȧ ρ̇ + a (ȧ·Ẋ_r));  returns (dX_o, dẊ_o = Q Ẋ_r, dẌ_o = Q Ẍ_r + c, Q, c).
    """
    x_r, xd_r, xdd_r = (np.asarray(v, dtype=float) for v in (x_r, xd_r, xdd_r))
    rho = float(np.linalg.norm(x_r))
    a = x_r / rho
    p = np.eye(2) - np.outer(a, a)
    q = np.eye(2) - r / rho * p
    a_dot = p @ xd_r / rho
    c = r / rho * (2.0 * a_dot * (a @ xd_r) + a * (a_dot @ xd_r))
    return x_r - r * a, q @ xd_r, q @ xdd_r + c, q, c


def rk4(accel, x0, v0, t_end: float, h: float):
    """RK4 for Ẍ = accel(t, X, Ẋ) (vectors); returns t (n+1,) and X (n+1, dim)."""
    x, v = np.array(x0, dtype=float), np.array(v0, dtype=float)
    n = int(round(t_end / h))
    out = np.empty((n + 1, len(x)))
    out[0] = x
    for k in range(n):
        t = k * h
        a1 = accel(t, x, v)
        a2 = accel(t + h / 2, x + h / 2 * v, v + h / 2 * a1)
        a3 = accel(t + h / 2, x + h / 2 * (v + h / 2 * a1), v + h / 2 * a2)
        a4 = accel(t + h, x + h * (v + h / 2 * a2), v + h * a3)
        x = x + h / 6 * (v + 2 * (v + h / 2 * a1) + 2 * (v + h / 2 * a2) + (v + h * a3))
        v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        out[k + 1] = x
    return np.arange(n + 1) * h, out


def eq9_task_rk4(t_end: float, obj, m_e, b_e, k_e, r: float, impedance, h: float = 2e-3):
    """Eq. 9 with eq. 8 (``a`` held constant over a step, docs/design.md §2) integrated by RK4 in task space,
    positions relative to X_d = X(0), from rest at 0; the arm realizes this exactly (eq. 10).

    obj(t) → (X_o, Ẋ_o, Ẍ_o) as (x, y) pairs; impedance(depth) → (M_o, B_o, K_o), 2×2 in force
    as row-major 4-tuples (``constant``, ``adaptive``).
    inside (|X_r| < r): (M_e + M_o) Ẍ = M_o Ẍ_o − B_e Ẋ − K_e X + B_o (Ẋ_o − Ẋ) + K_o dX_o,
                         X_r = X_o − X, dX_o = X_r − r X_r / |X_r|, depth = r − |X_r|
    outside:             M_e Ẍ = −B_e Ẋ − K_e X
    Written in floats (2×2 algebra by hand) to keep the tests fast. Returns t (n+1,), X (n+1, 2).
    """
    m_e, b_e, k_e = (_flat(a) for a in (m_e, b_e, k_e))

    def accel(t, x, v):
        xo, vo, ao = obj(t)
        xr = (xo[0] - x[0], xo[1] - x[1])
        dist = math.hypot(*xr)
        bv, kx = _mv(b_e, v), _mv(k_e, x)
        rest = (-bv[0] - kx[0], -bv[1] - kx[1])
        if dist >= r:
            return _solve(m_e, rest)
        m_o, b_o, k_o = impedance(r - dist)
        scale = 1.0 - r / dist if dist > 0.0 else 0.0
        ma, bw, kd = _mv(m_o, ao), _mv(b_o, (vo[0] - v[0], vo[1] - v[1])), _mv(k_o, (xr[0] * scale, xr[1] * scale))
        total = tuple(p + q for p, q in zip(m_e, m_o))
        return _solve(total, (ma[0] + rest[0] + bw[0] + kd[0], ma[1] + rest[1] + bw[1] + kd[1]))

    def ahead(y, dy, f):  # y + f·dy for pairs
        return (y[0] + f * dy[0], y[1] + f * dy[1])

    n = int(round(t_end / h))
    xs = np.zeros((n + 1, 2))
    x, v = (0.0, 0.0), (0.0, 0.0)
    for k in range(n):
        t = k * h
        a1 = accel(t, x, v)
        x2, v2 = ahead(x, v, 0.5 * h), ahead(v, a1, 0.5 * h)
        a2 = accel(t + 0.5 * h, x2, v2)
        x3, v3 = ahead(x, v2, 0.5 * h), ahead(v, a2, 0.5 * h)
        a3 = accel(t + 0.5 * h, x3, v3)
        x4, v4 = ahead(x, v3, h), ahead(v, a3, h)
        a4 = accel(t + h, x4, v4)
        x = tuple(x[i] + h / 6.0 * (v[i] + 2 * v2[i] + 2 * v3[i] + v4[i]) for i in range(2))
        v = tuple(v[i] + h / 6.0 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]) for i in range(2))
        xs[k + 1] = x
    return np.arange(n + 1) * h, xs


def _flat(m) -> tuple[float, float, float, float]:
    a = np.asarray(m, dtype=float)
    return tuple(float(c) for c in (np.diag(a) if a.ndim == 1 else a).reshape(4))


def _mv(m, v):
    return (m[0] * v[0] + m[1] * v[1], m[2] * v[0] + m[3] * v[1])


def _solve(m, b):
    """m⁻¹ b for a 2×2 m by Cramer's rule."""
    det = m[0] * m[3] - m[1] * m[2]
    return ((m[3] * b[0] - m[1] * b[1]) / det, (m[0] * b[1] - m[2] * b[0]) / det)


def constant(m_o, b_o, k_o):
    """A constant virtual impedance (matrices or diagonals), e.g. R(φ) M_o … for Fig. 5."""
    flat = tuple(_flat(a) for a in (m_o, b_o, k_o))
    return lambda depth: flat


def oscillation(center, amplitude: float, period: float, phase_deg: float, direction=(1.0, 0.0)):
    """X_o(t) = center + A sin(2π t / T + φ₀) u (docs/design.md §4's oscillate), with its derivatives."""
    norm = math.hypot(*direction)
    (cx, cy), (ux, uy) = center, (direction[0] / norm, direction[1] / norm)
    w, phase = 2.0 * math.pi / period, math.radians(phase_deg)

    def obj(t):
        p, dp, ddp = amplitude * math.sin(w * t + phase), amplitude * w * math.cos(w * t + phase), 0.0
        ddp = -w * w * p
        return (cx + p * ux, cy + p * uy), (dp * ux, dp * uy), (ddp * ux, ddp * uy)

    return obj


def closed_path(points, speed: float):
    """A closed polygon through ``points`` at constant ``speed`` (docs/design.md §4's path, loop = true)."""
    pts = np.asarray(points, dtype=float)
    pts = np.vstack([pts, pts[:1]])
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    starts = np.concatenate([[0.0], np.cumsum(lengths)])

    def obj(t):
        s = (speed * t) % starts[-1]
        i = min(int(np.searchsorted(starts, s, side="right")) - 1, len(seg) - 1)
        u = seg[i] / lengths[i]
        p = pts[i] + u * (s - starts[i])
        return (float(p[0]), float(p[1])), (speed * float(u[0]), speed * float(u[1])), (0.0, 0.0)

    return obj


def adaptive(zeta, omega_n, m_max, m_e, b_e, k_e, r: float):
    """Eqs. 21-23 per axis (T = I): B_o = 2 ω_n ζ (M_e + M_o) − B_e (21), K_o = ω_n² (M_e + M_o) − K_e (22),
    M_o = depth / r · M_max (23); diagonal matrices of a depth."""

    def impedance(depth):
        m_o = [depth / r * m_max[i] for i in range(2)]
        b_o = [2.0 * omega_n[i] * zeta[i] * (m_e[i] + m_o[i]) - b_e[i] for i in range(2)]
        k_o = [omega_n[i] ** 2 * (m_e[i] + m_o[i]) - k_e[i] for i in range(2)]
        return tuple((d[0], 0.0, 0.0, d[1]) for d in (m_o, b_o, k_o))

    return impedance


def rodrigues(axis, phi_rad: float) -> np.ndarray:
    """Rotation by φ about ``axis``: R = cos φ I + sin φ [u]× + (1 − cos φ) u uᵀ, u = axis / |axis|."""
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    cross = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return math.cos(phi_rad) * np.eye(3) + math.sin(phi_rad) * cross + (1.0 - math.cos(phi_rad)) * np.outer(u, u)


def eq9_space_rk4(t_end: float, obj, m_e, b_e, k_e, r: float, m_o, b_o, k_o, h: float = 5e-4):
    """Eq. 9 with eq. 8 (``a`` constant over a step) in 3-D task space, by RK4 with numpy 3×3 algebra;
    X relative to X_d = X(0), from rest at 0; M_o, B_o, K_o the constant impedance in force (3×3).

    inside (|X_r| < r): (M_e + M_o) Ẍ = M_o Ẍ_o − B_e Ẋ − K_e X + B_o (Ẋ_o − Ẋ) + K_o (X_r − r X_r/|X_r|)
    outside:             M_e Ẍ = −B_e Ẋ − K_e X
    obj(t) → (X_o, Ẋ_o, Ẍ_o), 3-vectors relative to X_d. Returns t (n+1,), X (n+1, 3).
    """

    def accel(t, x, v):
        xo, vo, ao = (np.asarray(c, dtype=float) for c in obj(t))
        xr = xo - x
        dist = float(np.linalg.norm(xr))
        rest = -b_e @ v - k_e @ x
        if dist >= r:
            return np.linalg.solve(m_e, rest)
        dx_o = xr * (1.0 - r / dist) if dist > 0.0 else np.zeros(3)
        return np.linalg.solve(m_e + m_o, m_o @ ao + rest + b_o @ (vo - v) + k_o @ dx_o)

    return rk4(accel, np.zeros(3), np.zeros(3), t_end, h)


def oscillation_3d(center, amplitude: float, period: float, phase_deg: float, direction):
    """X_o(t) = center + A sin(2π t / T + φ₀) u in 3-D, with its derivatives."""
    c, u = np.asarray(center, dtype=float), np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    w, phase = 2.0 * math.pi / period, math.radians(phase_deg)

    def obj(t):
        s = math.sin(w * t + phase)
        return c + amplitude * s * u, amplitude * w * math.cos(w * t + phase) * u, -amplitude * w * w * s * u

    return obj


def newton(g, guess, iterations: int) -> np.ndarray:
    """A root of ``g`` (R^d → R^d) by Newton's method from ``guess``, its Jacobian by central differences
    (h = 1e-7); stops when a step is under 1e-14 m."""
    x = np.array(guess, dtype=float)
    for _ in range(iterations):
        jac = np.empty((len(x), len(x)))
        for j in range(len(x)):
            e = np.zeros(len(x))
            e[j] = 1e-7
            jac[:, j] = (g(x + e) - g(x - e)) / 2e-7
        step = np.linalg.solve(jac, -g(x))
        x = x + step
        if np.max(np.abs(step)) < 1e-14:
            break
    return x


def apf_static_balance(k_e, eta: float, rho0: float, obj, guess=None, iterations: int = 60) -> np.ndarray:
    """dX at rest under Khatib's potential, positions from X_d: K_e dX = F(dX) with
    F = η (1/ρ − 1/ρ₀) ρ⁻² · (dX − X_o)/ρ, ρ = |dX − X_o| (the gradient of ½η(1/ρ − 1/ρ₀)², written
    out again here). Newton's method on G(dX) = K_e dX − F(dX), its Jacobian by central differences;
    the guess: on the line from X_o through X_d, (|X_o − X_d| + ρ₀)/2 from the object."""
    k_e, obj = np.asarray(k_e, dtype=float), np.asarray(obj, dtype=float)

    def force(dx):
        p = dx - obj
        rho = math.sqrt(float(p @ p))
        return np.zeros_like(p) if rho >= rho0 else eta * (1.0 / rho - 1.0 / rho0) / rho**2 * p / rho

    def g(dx):
        return k_e @ dx - force(dx)

    if guess is None:
        away = -obj / np.linalg.norm(obj)
        guess = obj + away * 0.5 * (np.linalg.norm(obj) + rho0)
    return newton(g, guess, iterations)


def sampled_loop(n: int, dt: float, seen, m_e, b_e, k_e, r: float, m_o, b_o, k_o, substeps: int = 1):
    """Eq. 9 with eq. 8 (a constant) as the sampled controller runs it with a camera: X from X_d = X(0),
    from rest; isotropic impedances (scalars). At step k the camera gives ``seen(k, X, V, A)`` →
    (X_r, Ẋ_r, Ẍ, closes) from the history X, V, A (n+1, 2) up to k − 1 (and X_k, V_k):
      closes = False (a relative camera): Ẍ = Ẍ_r, F_o = M_o Ẍ_r + B_o Ẋ_r + K_o dX_o is known;
      closes = True  (an object camera):  Ẍ = Ẍ_o, Ẍ_r = Ẍ_o − A_k, so (M_e + M_o) A_k = … solves it;
    dX_o = X_r − r X_r/|X_r| inside |X_r| < r, else F_o = 0. A_k = (F_o − B_e V_k − K_e X_k)/M_e is held
    over the step (the torque is); the plant advances by semi-implicit Euler in ``substeps`` parts.
    Returns X (n+1, 2) and F_o (n+1, 2); A[k] is the step's acceleration, (V_{k+1} − V_k)/dt."""
    xs, vs, accs, fs = (np.zeros((n + 1, 2)) for _ in range(4))
    for k in range(n + 1):
        x_r, v_r, acc, closes = seen(k, xs, vs, accs)
        x_r, v_r, acc = (np.asarray(a, dtype=float) for a in (x_r, v_r, acc))
        rest = -b_e * vs[k] - k_e * xs[k]
        rho = math.hypot(*x_r)
        inside = rho < r
        known = b_o * v_r + k_o * (x_r - r * x_r / rho) if inside else np.zeros(2)
        if closes and inside:
            accs[k] = (m_o * acc + known + rest) / (m_e + m_o)
            fs[k] = m_o * (acc - accs[k]) + known
        else:
            fs[k] = m_o * acc + known if inside else np.zeros(2)
            accs[k] = (fs[k] + rest) / m_e
        if k < n:
            x, v, h = xs[k].copy(), vs[k].copy(), dt / substeps
            for _ in range(substeps):
                v = v + accs[k] * h
                x = x + v * h
            xs[k + 1], vs[k + 1] = x, v
    return xs, fs


def several_static_balance(k_e, k_o, r: float, objects, combine: str = "sum", guess=None, iterations: int = 80):
    """dX at rest (X − X_d) with several fixed objects (positions from X_d), each inside the sphere
    pushing with eq. 8's spring alone at rest: F_k = K_o (X_r,k − r X_r,k/|X_r,k|), X_r,k = X_o,k − dX.
    "sum": K_e dX = Σ_k F_k over the objects inside; "nearest": the nearest object's F_k only.
    Newton's method with a central-difference Jacobian (written here, apart from the app)."""
    k_e, k_o = np.asarray(k_e, dtype=float), np.asarray(k_o, dtype=float)
    k_e = np.diag(k_e) if k_e.ndim == 1 else k_e
    k_o = np.diag(k_o) if k_o.ndim == 1 else k_o
    objects = [np.asarray(o, dtype=float) for o in objects]

    def force(dx):
        pushes = []
        for o in objects:
            x_r = o - dx
            rho = math.sqrt(float(x_r @ x_r))
            if rho < r:
                pushes.append((rho, k_o @ (x_r - r * x_r / rho)))
        if not pushes:
            return np.zeros_like(dx)
        if combine == "nearest":
            return min(pushes, key=lambda p: p[0])[1]
        return sum(p[1] for p in pushes)

    def g(dx):
        return k_e @ dx - force(dx)

    return newton(g, np.zeros(len(objects[0])) if guess is None else guess, iterations)


def eq9_several_rk4(t_end: float, objects, m_e, b_e, k_e, r: float, m_o, b_o, k_o, h: float = 1e-3):
    """Eq. 9 with several fixed objects (positions from X_d = X(0)), from rest at 0, by RK4: each
    object inside the sphere adds its eq. 8 force, the sum closing the loop on Ẍ (dẌ_o,k = −Ẍ):

        (M_e + n_in M_o) Ẍ = −B_e Ẋ − K_e X + Σ_in [−B_o Ẋ + K_o (X_r,k − r a_k)]

    (diagonal matrices as 2- or 3-vectors). Returns t (n+1,), X (n+1, d)."""
    m_e, b_e, k_e, m_o, b_o, k_o = (np.asarray(a, dtype=float) for a in (m_e, b_e, k_e, m_o, b_o, k_o))
    objects = [np.asarray(o, dtype=float) for o in objects]

    def accel(t, x, v):
        mass, force = m_e.copy(), -b_e * v - k_e * x
        for o in objects:
            x_r = o - x
            rho = math.sqrt(float(x_r @ x_r))
            if rho < r:
                mass = mass + m_o
                force = force - b_o * v + k_o * (x_r - r * x_r / rho)
        return force / mass

    d = len(objects[0])
    return rk4(accel, np.zeros(d), np.zeros(d), t_end, h)
