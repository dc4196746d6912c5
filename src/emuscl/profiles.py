"""Initial profiles of a layer: uniform, the planar CJ Taylor wave, tabulated CSV.

This is set-up code (run once per problem), written with NumPy; it is not a kernel.

Conventions
-----------
All quantities are SI.  A layer is a range of the *true* Lagrangian mass coordinate
``mu = integral rho dx`` (kg/m^2) split into ``n`` cells by ``mu_edges`` (length
``n + 1``, strictly increasing).  The user's / paper's mass coordinate is
``r = mu / rho_ref`` (m).  Every profile returns per-cell **mass averages**, which are
what the Lagrangian scheme stores:

* ``V``  -- average specific volume, ``V_bar = (x_right - x_left) / dmu`` (m^3/kg);
* ``u``  -- average velocity, ``u_bar = (1/dmu) integral u dmu`` = momentum / mass (m/s);
* ``E``  -- (gases) average total specific energy
  ``E_bar = (1/dmu) integral (e + u^2/2) dmu`` with the ideal-gas ``e = p V/(gamma - 1)``
  (J/kg);

and ``x_edges``, the Eulerian positions of the cell edges at ``t = 0`` (m).

Planar CJ Taylor wave (closed forms)
------------------------------------
An explosive slab of initial density ``rho0`` and thickness ``L`` (mass ``M = rho0 L``)
is initiated at its free face (vacuum behind it) at ``t = -tau_d``; the planar CJ
detonation runs at ``D`` and reaches the far face at ``t = 0``, so ``tau_d = L / D``.
Products are an ideal gas with ``gamma``; the strong-detonation (zero initial pressure)
CJ state is::

    p_CJ = rho0 D^2/(gamma+1),  u_CJ = D/(gamma+1),
    rho_CJ = rho0 (gamma+1)/gamma,  c_CJ = gamma D/(gamma+1),   u_CJ + c_CJ = D.

Behind the front the flow is the centred simple wave issuing from the initiation point
(``x = 0``, elapsed time ``t' = t + tau_d``): straight C+ characteristics
``x/t' = xi = u + c`` and the C- invariant ``u - 2c/(gamma-1) = u_CJ - 2c_CJ/(gamma-1)
= -D/(gamma-1)`` carried from the (constant) CJ front.  With ``s = c/c_CJ`` in [0, 1]::

    xi  = D (gamma s - 1)/(gamma - 1),         u = D (2 gamma s - gamma - 1)/(gamma^2 - 1),
    rho = rho_CJ s^(2/(gamma-1)),              p = p_CJ s^(2 gamma/(gamma-1))   (isentropic)

The fan spans ``xi`` from ``-D/(gamma-1)`` (vacuum, ``c = 0``, ``u = -D/(gamma-1)``) to
``D`` (CJ).  The mass between the free face and ``x`` is
``m = t' integral rho dxi = t' rho_CJ gamma D/(gamma+1) s^((gamma+1)/(gamma-1))
= rho0 D t' s^((gamma+1)/(gamma-1))``; at the front (``s = 1``) it is ``rho0 D t'``,
exactly the explosive consumed.  At ``t = 0`` (``t' = L/D``), with the mass fraction
``eta = (mu - mu_face)/M`` in [0, 1] and ``a = (gamma-1)/(gamma+1)``::

    s(eta)   = eta^a                                   (c = c_CJ eta^a)
    x(eta)   = L (gamma eta^a - 1)/(gamma - 1)         (from the initiation point)
    rho(eta) = rho_CJ eta^(2/(gamma+1))
    u(eta)   = D (2 gamma eta^a - gamma - 1)/(gamma^2 - 1)
    p(eta)   = p_CJ eta^(2 gamma/(gamma+1))
    e(eta)   = p/((gamma-1) rho) = c_CJ^2 eta^(2a)/(gamma (gamma-1))

(``dx/dmu = 1/rho`` holds identically.)  The free face sits at ``x = -L/(gamma-1)``
with ``rho = 0``; the far face at ``x = L`` carries the CJ state.  Cell averages are the
exact integrals of these power laws, written with the averages of powers
``A_q = (1/d eta) integral eta^q d eta`` (evaluated with ``log1p/expm1``, no
cancellation even for tiny cells)::

    V_bar = A_{-2/(gamma+1)} / rho_CJ
    u_bar = D (2 gamma A_a - gamma - 1)/(gamma^2 - 1)
    E_bar = c_CJ^2 A_{2a}/(gamma(gamma-1))
            + D^2 (4 gamma^2 A_{2a} - 4 gamma (gamma+1) A_a + (gamma+1)^2)/(2 (gamma^2-1)^2)

No quadrature is used anywhere.  The layer mass ``sum dmu`` is ``mu_edges[-1] -
mu_edges[0] = rho0 L`` by construction (``L`` is *defined* from it), so mass is exact.
Totals (integrated in ``x`` independently, see :func:`cj_taylor_wave_totals`): the
momentum is exactly zero (no external force acts on the initially resting slab: vacuum
behind, zero pressure ahead) and the total energy is ``rho0 L D^2/(2(gamma^2-1))``, the
released heat of the strong CJ detonation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

__all__ = [
    "cj_state",
    "cj_state_at",
    "cj_taylor_wave",
    "cj_taylor_wave_totals",
    "uniform",
    "table_profile",
    "table_layer_mass",
    "mass_edges_for_layer",
    "radial_mass_edges",
    "radial_table_profile",
]


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------


def _edges(mu_edges) -> np.ndarray:
    mu = np.asarray(mu_edges, dtype=float)
    if mu.ndim != 1 or mu.size < 2:
        raise ValueError("mu_edges must be a 1-D array with at least two entries")
    if not np.all(np.isfinite(mu)):
        raise ValueError("mu_edges must be finite")
    if not np.all(np.diff(mu) > 0.0):
        raise ValueError("mu_edges must be strictly increasing")
    return mu


def _power_mean(eta_l: np.ndarray, d_eta: np.ndarray, q: float) -> np.ndarray:
    """Mean of ``eta^q`` over ``[eta_l, eta_l + d_eta]`` (``q > -1``, ``eta_l >= 0``).

    ``(eta_r^(q+1) - eta_l^(q+1)) / ((q+1) d_eta)`` evaluated as
    ``eta_l^q expm1((q+1) log1p(d/eta_l)) / ((q+1) d/eta_l)`` so that it keeps full
    relative accuracy for cells much narrower than ``eta_l``.
    """
    eta_l = np.asarray(eta_l, dtype=float)
    d_eta = np.asarray(d_eta, dtype=float)
    qp1 = q + 1.0
    out = np.empty(np.broadcast(eta_l, d_eta).shape)
    zero = eta_l <= 0.0
    pos = ~zero
    if np.any(zero):
        out[zero] = d_eta[zero] ** q / qp1
    if np.any(pos):
        el = eta_l[pos]
        r = d_eta[pos] / el
        out[pos] = el**q * np.expm1(qp1 * np.log1p(r)) / (qp1 * r)
    return out


# ---------------------------------------------------------------------------
# CJ Taylor wave
# ---------------------------------------------------------------------------


def cj_state(*, rho0: float, D: float, gamma: float) -> dict:
    """Strong-detonation CJ state of an ideal-gas product: ``rho, u, p, c, e`` (SI)."""
    _check_cj(rho0, D, gamma)
    gp1 = gamma + 1.0
    rho = rho0 * gp1 / gamma
    p = rho0 * D * D / gp1
    return dict(rho=rho, u=D / gp1, p=p, c=gamma * D / gp1, e=p / ((gamma - 1.0) * rho))


def _check_cj(rho0, D, gamma):
    if not (rho0 > 0.0 and math.isfinite(rho0)):
        raise ValueError(f"rho0 must be positive, got {rho0}")
    if not (D > 0.0 and math.isfinite(D)):
        raise ValueError(f"D must be positive, got {D}")
    if not (gamma > 1.0 and math.isfinite(gamma)):
        raise ValueError(f"gamma must exceed 1, got {gamma}")


def cj_state_at(
    mu,
    *,
    rho0: float,
    D: float,
    gamma: float,
    mass: float,
    mu_face: float = 0.0,
    x_right: float = 0.0,
) -> dict:
    """Point values of the CJ Taylor wave at ``t = 0`` (the front at the far face).

    ``mu`` -- mass coordinate(s) in kg/m^2; ``mu_face`` the mass coordinate of the free
    face (the layer's left end) and ``mass = rho0 L`` the layer mass, so
    ``eta = (mu - mu_face)/mass`` must lie in [0, 1].  Returns a dict of arrays
    ``rho, u, p, c, e`` and ``x`` (Eulerian position, the far face placed at
    ``x_right``).  At ``eta = 1`` this is exactly the CJ state; at ``eta = 0`` the
    vacuum border (``rho = p = c = 0``, ``u = -D/(gamma-1)``).
    """
    _check_cj(rho0, D, gamma)
    if not mass > 0.0:
        raise ValueError("mass must be positive")
    eta = (np.asarray(mu, dtype=float) - mu_face) / mass
    tol = 1e-14
    if np.any(eta < -tol) or np.any(eta > 1.0 + tol):
        raise ValueError("mu outside the layer [mu_face, mu_face + mass]")
    eta = np.clip(eta, 0.0, 1.0)
    cj = cj_state(rho0=rho0, D=D, gamma=gamma)
    gp1, gm1 = gamma + 1.0, gamma - 1.0
    a = gm1 / gp1
    s = eta**a
    L = mass / rho0
    return dict(
        rho=cj["rho"] * eta ** (2.0 / gp1),
        u=D * (2.0 * gamma * s - gp1) / (gp1 * gm1),
        p=cj["p"] * eta ** (2.0 * gamma / gp1),
        c=cj["c"] * s,
        e=cj["e"] * s * s,
        x=x_right + L * gamma * (s - 1.0) / gm1,
    )


def cj_taylor_wave(
    mu_edges,
    *,
    rho0: float,
    D: float,
    gamma: float,
    p_ambient: float = 0.0,
    x_right: float = 0.0,
) -> dict:
    """Cell averages of the planar CJ Taylor wave in a free-face-initiated slab.

    ``mu_edges`` spans the explosive layer: the free face (vacuum border, ``rho -> 0``)
    at ``mu_edges[0]``, the detonation front with the CJ state at ``mu_edges[-1]``,
    which it reaches at ``t = 0``.  The slab's original thickness is
    ``L = (mu_edges[-1] - mu_edges[0]) / rho0``.  ``p_ambient`` is accepted for the
    record only: the strong-detonation CJ state ignores the ambient pressure.

    Returns ``dict(V, u, E, x_edges)``: exact mass averages (closed forms in the module
    docstring, no quadrature) of ``1/rho``, ``u`` and ``e + u^2/2``, and the Eulerian
    edge positions with ``x_edges[-1] = x_right`` and
    ``x_edges[0] = x_right - gamma L/(gamma - 1)``.  ``V * diff(mu_edges)`` equals
    ``diff(x_edges)`` to rounding (both are closed forms).
    """
    _check_cj(rho0, D, gamma)
    if not (math.isfinite(p_ambient) and p_ambient >= 0.0):
        raise ValueError(f"p_ambient must be finite and >= 0, got {p_ambient}")
    mu = _edges(mu_edges)
    mass = mu[-1] - mu[0]
    L = mass / rho0
    cj = cj_state(rho0=rho0, D=D, gamma=gamma)
    gp1, gm1 = gamma + 1.0, gamma - 1.0
    a = gm1 / gp1

    eta = (mu - mu[0]) / mass
    eta[-1] = 1.0
    eta_l = eta[:-1]
    d_eta = np.diff(mu) / mass

    A_v = _power_mean(eta_l, d_eta, -2.0 / gp1)
    A_a = _power_mean(eta_l, d_eta, a)
    A_2a = _power_mean(eta_l, d_eta, 2.0 * a)

    V = A_v / cj["rho"]
    u = D * (2.0 * gamma * A_a - gp1) / (gp1 * gm1)
    e = cj["c"] ** 2 * A_2a / (gamma * gm1)
    k2 = D * D * (4.0 * gamma**2 * A_2a - 4.0 * gamma * gp1 * A_a + gp1**2) / (2.0 * (gp1 * gm1) ** 2)
    E = e + k2
    x_edges = x_right + L * gamma * (eta**a - 1.0) / gm1
    return dict(V=V, u=u, E=E, x_edges=x_edges)


def cj_taylor_wave_totals(rho0: float, D: float, gamma: float, L: float) -> dict:
    """Closed-form layer totals of the CJ Taylor wave at ``t = 0`` (per unit area).

    Derived by integrating the fan in ``x`` (``dx = (L/D) dxi = (L/D) gamma D/(gamma-1)
    ds``), independently of the per-cell integration in ``mu``::

        mass      = rho0 L
        momentum  = 0
        internal  = rho0 L gamma D^2 / ((gamma^2 - 1)(3 gamma - 1))
        kinetic   = rho0 L D^2 / (2 (gamma + 1)(3 gamma - 1))
        energy    = internal + kinetic = rho0 L D^2 / (2 (gamma^2 - 1))

    plus ``front_x = L`` and ``face_x = -L/(gamma-1)`` (from the initiation point).
    """
    _check_cj(rho0, D, gamma)
    gp1, gm1 = gamma + 1.0, gamma - 1.0
    M = rho0 * L
    internal = M * gamma * D * D / (gp1 * gm1 * (3.0 * gamma - 1.0))
    kinetic = M * D * D / (2.0 * gp1 * (3.0 * gamma - 1.0))
    return dict(
        mass=M,
        momentum=0.0,
        internal=internal,
        kinetic=kinetic,
        energy=M * D * D / (2.0 * gp1 * gm1),
        front_x=L,
        face_x=-L / gm1,
    )


# ---------------------------------------------------------------------------
# uniform
# ---------------------------------------------------------------------------


def uniform(mu_edges, V, u, E=None, *, x_left: float = 0.0) -> dict:
    """Uniform state: ``V, u`` (and ``E`` if given) broadcast to every cell.

    Returns ``dict(V, u, E, x_edges)`` (``E`` is ``None`` when not given) with
    ``x_edges = x_left + cumsum(V dmu)``.
    """
    mu = _edges(mu_edges)
    n = mu.size - 1
    dmu = np.diff(mu)
    Va = np.broadcast_to(np.asarray(V, dtype=float), (n,)).copy()
    if np.any(Va <= 0.0):
        raise ValueError("V must be positive")
    ua = np.broadcast_to(np.asarray(u, dtype=float), (n,)).copy()
    Ea = None if E is None else np.broadcast_to(np.asarray(E, dtype=float), (n,)).copy()
    x_edges = x_left + np.concatenate(([0.0], np.cumsum(Va * dmu)))
    return dict(V=Va, u=ua, E=Ea, x_edges=x_edges)


# ---------------------------------------------------------------------------
# tabulated profiles
# ---------------------------------------------------------------------------

_SMALL_Q = 1e-3


def _inv_means(q: np.ndarray):
    """``I0 = int_0^1 dt/(1+q t)`` and ``I1 = int_0^1 t dt/(1+q t)``, stable near 0."""
    q = np.asarray(q, dtype=float)
    small = np.abs(q) < _SMALL_Q
    qs = np.where(small, 1.0, q)
    I0 = np.log1p(qs) / qs
    I1 = (1.0 - I0) / qs
    if np.any(small):
        z = q[small]
        s0 = np.zeros_like(z)
        s1 = np.zeros_like(z)
        term = np.ones_like(z)
        for n in range(12):  # |q| < 1e-3: truncation < 1e-36
            s0 += term / (n + 1)
            s1 += term / (n + 2)
            term = term * (-z)
        I0 = I0.copy()
        I1 = I1.copy()
        I0[small] = s0
        I1[small] = s1
    return I0, I1


def _read_columns(columns: Mapping, coord: str):
    if coord not in ("x", "r"):
        raise ValueError(f"coord must be 'x' or 'r', got {coord!r}")
    for k in (coord, "rho", "u", "p"):
        if k not in columns:
            raise ValueError(f"table column {k!r} missing (have {sorted(columns)})")
    q = np.asarray(columns[coord], dtype=float)
    rho = np.asarray(columns["rho"], dtype=float)
    u = np.asarray(columns["u"], dtype=float)
    p = np.asarray(columns["p"], dtype=float)
    if q.ndim != 1 or q.size < 2 or not (rho.shape == u.shape == p.shape == q.shape):
        raise ValueError("table columns must be 1-D, of equal length >= 2")
    if not all(np.all(np.isfinite(c)) for c in (q, rho, u, p)):
        raise ValueError("table contains non-finite values")
    if not np.all(np.diff(q) > 0.0):
        raise ValueError(f"table column {coord!r} must be strictly increasing")
    if np.any(rho <= 0.0):
        raise ValueError("table density must be positive")
    return q, rho, u, p


def _lin(qn, fn, seg, qq):
    """Linear interpolant of node values ``fn`` on segment ``seg`` at ``qq``."""
    t = (qq - qn[seg]) / (qn[seg + 1] - qn[seg])
    return fn[seg] + (fn[seg + 1] - fn[seg]) * t


def _subintervals(edges: np.ndarray, nodes: np.ndarray):
    """Merge cell edges with interior table nodes: returns points, cell index, segment."""
    inner = nodes[(nodes > edges[0]) & (nodes < edges[-1])]
    pts = np.union1d(edges, inner)
    mid = 0.5 * (pts[:-1] + pts[1:])
    cell = np.searchsorted(edges, mid, side="right") - 1
    seg = np.clip(np.searchsorted(nodes, mid, side="right") - 1, 0, nodes.size - 2)
    return pts, cell, seg


def _x_of_mass(xn, rhon, x_left, m_rel, tol):
    """Positions where the cumulative mass of piecewise-linear rho(x) from x_left is m_rel."""
    if x_left < xn[0] - tol * max(1.0, abs(xn[0])) or x_left > xn[-1]:
        raise ValueError(f"x_left = {x_left} is outside the table's x range [{xn[0]}, {xn[-1]}]")
    x_left = max(x_left, xn[0])
    k0 = int(np.clip(np.searchsorted(xn, x_left, side="right") - 1, 0, xn.size - 2))
    # nodes: x_left, then the table nodes beyond it
    xs = np.concatenate(([x_left], xn[k0 + 1 :]))
    rs = np.concatenate(([_lin(xn, rhon, np.array(k0), x_left)], rhon[k0 + 1 :]))
    dm = 0.5 * (rs[:-1] + rs[1:]) * np.diff(xs)
    cum = np.concatenate(([0.0], np.cumsum(dm)))
    total = cum[-1]
    if m_rel[-1] > total * (1.0 + tol):
        raise ValueError(
            f"table x range ends before the layer's mass is reached "
            f"(table holds {total:.17g} kg/m^2 beyond x_left, layer needs {m_rel[-1]:.17g})"
        )
    j = np.clip(np.searchsorted(cum, m_rel, side="right") - 1, 0, xs.size - 2)
    dmass = np.maximum(m_rel - cum[j], 0.0)
    r0 = rs[j]
    g = (rs[j + 1] - r0) / (xs[j + 1] - xs[j])
    # g xi^2/2 + r0 xi - dmass = 0, stable root (valid for g = 0)
    xi = 2.0 * dmass / (r0 + np.sqrt(np.maximum(r0 * r0 + 2.0 * g * dmass, 0.0)))
    x = xs[j] + xi
    x[0] = x_left
    return np.minimum(x, xs[-1])


def table_layer_mass(columns: Mapping, coord: str, lo: float, hi: float, rho_ref: float = 1.0) -> float:
    """Mass (kg/m^2) of the piecewise-linear table profile between ``lo`` and ``hi``.

    ``coord='x'``: the integral of ``rho(x)`` over ``[lo, hi]`` (m); ``coord='r'``:
    simply ``rho_ref (hi - lo)``.
    """
    if coord == "r":
        return rho_ref * (hi - lo)
    q, rho, _, _ = _read_columns(columns, coord)
    if lo < q[0] or hi > q[-1] or not hi > lo:
        raise ValueError(f"[{lo}, {hi}] not inside the table's x range [{q[0]}, {q[-1]}]")
    pts, _, seg = _subintervals(np.array([lo, hi]), q)
    r0 = _lin(q, rho, seg, pts[:-1])
    r1 = _lin(q, rho, seg, pts[1:])
    return float(np.sum(0.5 * (r0 + r1) * np.diff(pts)))


def table_profile(
    mu_edges,
    columns: Mapping,
    coord: str,
    rho_ref: float = 1.0,
    x_left: float = 0.0,
    phase_gamma: float | None = None,
) -> dict:
    """Cell averages of a tabulated profile, piecewise linear in the table's coordinate.

    ``columns`` maps ``coord`` (``'x'``, m, Eulerian at ``t = 0``; or ``'r'``, m, the
    mass coordinate ``r = mu/rho_ref``) and ``'rho'`` (kg/m^3), ``'u'`` (m/s), ``'p'``
    (Pa) to equal-length arrays; ``coord`` strictly increasing, ``rho > 0``.  ``rho``,
    ``u`` and ``p`` are linear in the table coordinate between its nodes (no
    extrapolation: the table must cover the layer).

    * ``coord='r'``: cell ``i`` is ``[mu_edges[i], mu_edges[i+1]] / rho_ref`` in the
      table; ``x_edges = x_left + cumsum(V dmu)``.
    * ``coord='x'``: the layer starts at ``x = x_left`` (the position of
      ``mu_edges[0]``); the cell edges are where the cumulative mass
      ``int_{x_left}^{x} rho dx`` equals ``mu_edges - mu_edges[0]``, solved exactly per
      table segment (a quadratic); they are returned as ``x_edges``.

    Returns ``dict(V, u, p_avg, E, x_edges)``, all exact integrals of the interpolant
    over each cell (closed forms; polynomials by Simpson's rule, which is exact for
    them, and ``int dmu/rho``, ``int p/rho dmu`` by logarithms for ``coord='r'``):

    * ``V = (x_{i+1} - x_i)/dmu`` -- mass-averaged specific volume;
    * ``u = (1/dmu) int u dmu`` -- mass-averaged velocity (momentum / mass);
    * ``p_avg = (1/dmu) int p dmu`` -- mass-averaged pressure (for solids and water,
      whose state the caller builds from ``V``, ``u`` and this pressure);
    * ``E = (1/dmu) int (p/((gamma-1) rho) + u^2/2) dmu`` -- mass-averaged total specific
      energy of an ideal gas with ``gamma = phase_gamma``; ``None`` unless
      ``phase_gamma`` is given.
    """
    mu = _edges(mu_edges)
    qn, rhon, un, pn = _read_columns(columns, coord)
    if phase_gamma is not None and not phase_gamma > 1.0:
        raise ValueError("phase_gamma must exceed 1")
    if not rho_ref > 0.0:
        raise ValueError("rho_ref must be positive")
    dmu = np.diff(mu)
    n = dmu.size
    tol = 1e-12

    if coord == "x":
        x_edges = _x_of_mass(qn, rhon, float(x_left), mu - mu[0], tol)
        if not np.all(np.diff(x_edges) > 0.0):
            raise ValueError("cells too narrow to resolve in x (non-increasing cell edges)")
        pts, cell, seg = _subintervals(x_edges, qn)
        h = np.diff(pts)
        xa, xb = pts[:-1], pts[1:]
        xm = 0.5 * (xa + xb)
        R = [_lin(qn, rhon, seg, z) for z in (xa, xm, xb)]
        U = [_lin(qn, un, seg, z) for z in (xa, xm, xb)]
        P = [_lin(qn, pn, seg, z) for z in (xa, xm, xb)]

        def simpson(f):
            return h * (f[0] + 4.0 * f[1] + f[2]) / 6.0

        mom = np.bincount(cell, simpson([r * v for r, v in zip(R, U)]), n)
        pint = np.bincount(cell, simpson([r * v for r, v in zip(R, P)]), n)
        V = np.diff(x_edges) / dmu
        u = mom / dmu
        p_avg = pint / dmu
        E = None
        if phase_gamma is not None:
            eint = np.bincount(cell, simpson(P), n) / (phase_gamma - 1.0)  # int p dx
            kin = np.bincount(cell, simpson([0.5 * r * v * v for r, v in zip(R, U)]), n)
            E = (eint + kin) / dmu
        return dict(V=V, u=u, p_avg=p_avg, E=E, x_edges=x_edges)

    # coord == 'r': integrate in mu directly
    r_edges = mu / rho_ref
    span = max(abs(qn[0]), abs(qn[-1]), r_edges[-1] - r_edges[0])
    if r_edges[0] < qn[0] - tol * span or r_edges[-1] > qn[-1] + tol * span:
        raise ValueError(
            f"layer r range [{r_edges[0]}, {r_edges[-1]}] not inside the table's "
            f"r range [{qn[0]}, {qn[-1]}]"
        )
    pts, cell, seg = _subintervals(r_edges, qn)
    pts_c = np.clip(pts, qn[0], qn[-1])
    hmu = np.diff(pts) * rho_ref
    ra, rb = _lin(qn, rhon, seg, pts_c[:-1]), _lin(qn, rhon, seg, pts_c[1:])
    ua, ub = _lin(qn, un, seg, pts_c[:-1]), _lin(qn, un, seg, pts_c[1:])
    pa, pb = _lin(qn, pn, seg, pts_c[:-1]), _lin(qn, pn, seg, pts_c[1:])
    I0, I1 = _inv_means((rb - ra) / ra)
    vol = np.bincount(cell, hmu * I0 / ra, n)
    V = vol / dmu
    u = np.bincount(cell, hmu * 0.5 * (ua + ub), n) / dmu
    p_avg = np.bincount(cell, hmu * 0.5 * (pa + pb), n) / dmu
    E = None
    if phase_gamma is not None:
        pv = hmu * (pa * I0 + (pb - pa) * I1) / ra  # int p/rho dmu
        kin = hmu * (ua * ua + ua * ub + ub * ub) / 6.0  # int u^2/2 dmu
        E = (np.bincount(cell, pv, n) / (phase_gamma - 1.0) + np.bincount(cell, kin, n)) / dmu
    x_edges = x_left + np.concatenate(([0.0], np.cumsum(vol)))
    return dict(V=V, u=u, p_avg=p_avg, E=E, x_edges=x_edges)


# ---------------------------------------------------------------------------
# mass edges
# ---------------------------------------------------------------------------


def radial_mass_edges(mu_edges, x, rho: float, exponent: int) -> np.ndarray:
    """The mass edges of a uniform layer of density ``rho`` spanning ``x = (x0, x1)`` in
    cylindrical (``exponent`` 1) or spherical (2) geometry, with its cells spaced in x as
    the planar ``mu_edges`` (:func:`mass_edges_for_layer`) space them:
    mu = mu_0 + rho (x^(n+1) - x0^(n+1))/(n+1)."""
    mu_edges = np.asarray(mu_edges, dtype=float)
    x0, x1 = float(x[0]), float(x[1])
    x_edges = x0 + (mu_edges - mu_edges[0]) / rho
    x_edges[-1] = x1
    k = exponent + 1.0
    return mu_edges[0] + rho * (x_edges ** k - x0 ** k) / k


def mass_edges_for_layer(
    *,
    x: tuple[float, float] | None = None,
    r: tuple[float, float] | None = None,
    cells: int,
    grading: float = 1.0,
    rho: float | None = None,
    rho_ref: float = 1.0,
    mass: float | None = None,
    mu_start: float | None = None,
) -> np.ndarray:
    """Mass-coordinate cell edges ``mu_edges`` (kg/m^2, length ``cells + 1``) of a layer.

    Give exactly one extent:

    * ``r=(r0, r1)`` (m, mass coordinate): the layer spans ``mu = rho_ref r0 ..
      rho_ref r1`` (``mu_start``, if given, overrides the start; the mass stays
      ``rho_ref (r1 - r0)``);
    * ``x=(x0, x1)`` (m): the mass is ``rho (x1 - x0)`` for a uniform density ``rho``,
      or ``mass`` (e.g. :func:`table_layer_mass` or ``rho0 L`` of the explosive) when the
      density is not uniform; the layer starts at ``mu_start`` (default 0, normally the
      mass of the layers to its left).

    ``grading`` is the ratio of the last to the first cell's mass width; widths grow
    geometrically, ``dmu_i = dmu_0 q^i`` with ``q = grading^(1/(cells-1))``.  The last
    edge is set exactly to ``mu_start + mass``.
    """
    if (x is None) == (r is None):
        raise ValueError("give exactly one of x=(x0, x1) or r=(r0, r1)")
    cells = int(cells)
    if cells < 1:
        raise ValueError("cells must be >= 1")
    if not (grading > 0.0 and math.isfinite(grading)):
        raise ValueError("grading must be positive")
    if r is not None:
        r0, r1 = map(float, r)
        if not r1 > r0:
            raise ValueError("r extent must be increasing")
        M = rho_ref * (r1 - r0)
        start = rho_ref * r0 if mu_start is None else float(mu_start)
    else:
        x0, x1 = map(float, x)
        if not x1 > x0:
            raise ValueError("x extent must be increasing")
        if mass is not None:
            M = float(mass)
        elif rho is not None:
            if not rho > 0.0:
                raise ValueError("rho must be positive")
            M = float(rho) * (x1 - x0)
        else:
            raise ValueError("an x extent needs rho (uniform density) or mass")
        start = 0.0 if mu_start is None else float(mu_start)
    if not M > 0.0:
        raise ValueError("layer mass must be positive")
    i = np.arange(cells + 1, dtype=float)
    if cells == 1 or grading == 1.0:
        frac = i / cells
    else:
        lq = math.log(grading) / (cells - 1)
        frac = np.expm1(i * lq) / math.expm1(cells * lq)
    edges = start + M * frac
    edges[0] = start
    edges[-1] = start + M
    return edges


#: Gauss-Legendre nodes and weights on [0, 1], three points: exact for the degree-5
#: integrands of :func:`radial_table_profile` (rho u^2 x^2 with linear rho, u).
_GAUSS_T = np.array([0.5 - 0.5 * math.sqrt(0.6), 0.5, 0.5 + 0.5 * math.sqrt(0.6)])
_GAUSS_W = np.array([5.0, 8.0, 5.0]) / 18.0


def _radial_mass(qn, rhon, x, exponent: int) -> np.ndarray:
    """m(x) = integral from qn[0] to x of rho(s) s^n ds for the piecewise-linear rho."""
    k1, k2 = exponent + 1.0, exponent + 2.0
    slope = np.diff(rhon) / np.diff(qn)
    icpt = rhon[:-1] - slope * qn[:-1]

    def part(seg, lo, hi):
        return icpt[seg] * (hi ** k1 - lo ** k1) / k1 + slope[seg] * (hi ** k2 - lo ** k2) / k2

    nodes = np.concatenate([[0.0], np.cumsum(part(np.arange(qn.size - 1), qn[:-1], qn[1:]))])
    x = np.asarray(x, dtype=float)
    seg = np.clip(np.searchsorted(qn, x, side="right") - 1, 0, qn.size - 2)
    return nodes[seg] + part(seg, qn[seg], x)


def radial_table_profile(mu_edges, columns: Mapping, x_left: float, exponent: int,
                         mu_start: float = 0.0, phase_gamma: float | None = None) -> dict:
    """:func:`table_profile` for ``coord='x'`` off planar: x is the radius and the mass
    coordinate is mass per radian and metre (``exponent`` 1) or per steradian (2),
    dmu = rho x^n dx. The cell edges ``x_edges`` are those of the planar table layer
    with the planar ``mu_edges`` (equal planar masses int rho dx, graded as the deck
    says: for a uniform table the equal widths of a uniform layer off planar,
    :func:`radial_mass_edges`); the geometric ``mu_edges`` (from ``mu_start``) are the
    exact masses int rho x^n dx of the table's piecewise-linear rho between them. The
    cells hold the mass averages V = (x_R^(n+1) - x_L^(n+1)) / ((n+1) dmu) (the cell's
    volume over its mass), u = int rho u dV / dmu, p_avg = int rho p dV / dmu and, for a
    gas, E = int (p/(gamma - 1) + rho u^2/2) dV / dmu, with dV = x^n dx and every
    integral exact (three-point Gauss-Legendre on each piece between cell edges and
    table rows)."""
    mu = _edges(mu_edges)
    qn, rhon, un, pn = _read_columns(columns, "x")
    x_edges = _x_of_mass(qn, rhon, float(x_left), mu - mu[0], 1e-12)
    if not np.all(np.diff(x_edges) > 0.0):
        raise ValueError("cells too narrow to resolve in x (non-increasing cell edges)")
    m = _radial_mass(qn, rhon, x_edges, exponent)
    mu_radial = mu_start + (m - m[0])
    pts, cell, seg = _subintervals(x_edges, qn)
    h = np.diff(pts)
    n = mu.size - 1

    def integral(f):
        total = np.zeros(pts.size - 1)
        for t, w in zip(_GAUSS_T, _GAUSS_W):
            z = pts[:-1] + t * h
            total += w * f(_lin(qn, rhon, seg, z), _lin(qn, un, seg, z), _lin(qn, pn, seg, z)) \
                * z ** exponent
        return np.bincount(cell, total * h, n)

    dmu = np.diff(mu_radial)
    k = exponent + 1.0
    V = (x_edges[1:] ** k - x_edges[:-1] ** k) / k / dmu
    u = integral(lambda r, v, p: r * v) / dmu
    p_avg = integral(lambda r, v, p: r * p) / dmu
    E = None
    if phase_gamma is not None:
        E = integral(lambda r, v, p: p / (phase_gamma - 1.0) + 0.5 * r * v * v) / dmu
    return dict(mu_edges=mu_radial, V=V, u=u, p_avg=p_avg, E=E, x_edges=x_edges)
