"""The exact solid-water-gas-vacuum node Riemann solver (Section 3, (3.14)-(3.19)).

:func:`solve_node` is the kernel the scheme calls at every node and the Python facade
(:mod:`emuscl.riemann.solution`) calls once. Rows of ``params`` select the materials;
row -1 is vacuum. It returns a :class:`NodeSolution`:

==============  ==============================================================
field           holds
==============  ==============================================================
status          ``OK``, ``NOT_CONVERGED`` or ``INVALID_STATE``
vacuum          1 when a vacuum opens (or a side is vacuum), else 0
p_star          P*, Pa (0 on both borders of a vacuum, (3.15))
u_star_left     u* of the left side's border, m/s
u_star_right    u* of the right side's border (equal to the left one unless vacuum)
v_star_left     V* behind the left waves, m^3/kg
v_star_right    V* behind the right waves
c_star_left     C*, the star state's Lagrangian sound speed, left (for the GRP (4.4))
c_star_right    C*, right
w_left          W, the left leading wave speed (for (5.10)), kg m^-2 s^-1
w_right         W, right
kind_left       wave pattern code of the left side (:mod:`emuscl.riemann.wavecurves`)
kind_right      wave pattern code of the right side
iterations      root-finding iterations taken
row_left        (a_1, a_2, b_1, b_2): the left side's row of the GRP (4.4a)
                (:func:`emuscl.riemann.grp.side_row`)
row_right       the right side's row
==============  ==============================================================

Root finding (3.18): F(P) = f_l(P) + f_r(P) + u_r - u_l is increasing on (P_v, inf)
(Lemma 3.1), so a vacuum opens iff F(P_v) >= 0 (3.2)/(3.23). Otherwise Newton's method
runs inside a bracket [lo, hi] that it updates at every iterate and falls back to
bisection whenever a Newton step would leave it; F is concave except at the kink
P_2 of a solid (where its slope jumps up), so the bracket, not concavity, guarantees
convergence.
"""

from __future__ import annotations

import math
from collections import namedtuple

from numba import njit

from ..eos import minimum_pressure
from ..jit import INLINE, JIT
from ..materials import GAMMA, GAS, PHASE, YIELD_Y
from ..mie_gruneisen import (
    elastic_lagrangian_c2, hydrostatic_c2, is_mie_gruneisen, state_energy,
)
from .grp import acoustic_row, gas_side_row, side_row
from .mg_curves import NO_REF, mg_reference, mg_star_from, mg_warm_start
from .wavecurves import (
    MG_SIDE,
    NO_WAVE,
    S_C,
    S_P,
    S_P1,
    S_P2,
    S_PHASE,
    curve_curvature,
    gas_curvature,
    gas_curve,
    gas_waves,
    side_state,
    side_waves,
    wave_curve,
)

OK = 0
NOT_CONVERGED = 1
INVALID_STATE = 2

# Which side of a node a one-sided problem's material lies on (the float ``sign`` of
# free_border and solve_side_given_*; u* = u + sign f): right of it (the domain's left
# end, a vacuum's right border) or left of it.
MATERIAL_RIGHT = 1.0
MATERIAL_LEFT = -1.0

#: The result of :func:`solve_node` (the module docstring lists the fields).
NodeSolution = namedtuple("NodeSolution", (
    "status", "vacuum", "p_star", "u_star_left", "u_star_right", "v_star_left",
    "v_star_right", "c_star_left", "c_star_right", "w_left", "w_right", "kind_left",
    "kind_right", "iterations", "row_left", "row_right"))

MAX_ITERATIONS = 100
# Relative jump between the two states below which Newton starts from the acoustic
# estimate (error ~ jump^2, below the warm start's ~1e-7 of a smooth wave) not p_guess.
WEAK_JUMP = 1e-4


@njit(**INLINE)
def state_is_valid(params, row, V, u, P, tau):
    """A finite state inside its EOS: V > 0, P above the EOS floor (gas: P > 0); an MGR
    state (:func:`mg_state_is_valid`) also by its shear."""
    if not (math.isfinite(V) and math.isfinite(u) and math.isfinite(P)) or V <= 0.0:
        return False
    if int(params[row, PHASE]) == GAS:
        return P > 0.0
    if is_mie_gruneisen(params, row):
        return mg_state_is_valid(params, row, V, P, tau)
    return P > minimum_pressure(params, row)


@njit(**JIT)
def mg_state_is_valid(params, row, V, P, tau):
    """An MGR state: below the Hugoniot's limit, a finite energy, |tau| <= Y/2 and a
    positive hydrostatic sound speed (so that its isentrope falls with V)."""
    if not (math.isfinite(tau) and abs(tau) <= 0.5 * params[row, YIELD_Y] * (1.0 + 1e-12)):
        return False
    e = state_energy(params, row, V, P, tau)
    return math.isfinite(e) and hydrostatic_c2(params, row, V, e, P) > 0.0


@njit(**JIT)
def mg_sound_speed(params, row, V, P, tau):
    """The elastic Lagrangian sound speed of an MGR state (its side's C_s)."""
    e = state_energy(params, row, V, P, tau)
    return math.sqrt(elastic_lagrangian_c2(params, row, V, e, P))


@njit(**JIT)
def free_border(side, u, sign):
    """The border of a material next to a vacuum (3.15), P* = 0: (u*, V*, C*, W, kind,
    GRP row).

    ``sign`` is MATERIAL_RIGHT when the material lies right of the node
    (u* = u + f(0)), MATERIAL_LEFT when it lies left (u* = u - f(0)); a float, so that
    Numba compiles this once."""
    return _free_border_from(side, u, sign, NO_MEMO)


@njit(**JIT)
def _free_border_from(side, u, sign, memo):
    """:func:`free_border`, an MGR side's evaluation from its memo (:func:`_curve_at`)."""
    if side[S_PHASE] == MG_SIDE:  # one evaluation gives both (its release costs most)
        f, df, v_star, c_star, kind, w, b, c, d, e = _mg_star_at(side, 0.0, memo)[1]
    else:
        f, df = wave_curve(side, 0.0)
        v_star, c_star, kind, w, b, c, d = side_waves(side, 0.0)
    return u + sign * f, v_star, c_star, w, kind, side_row(side, kind, 0.0, v_star, c_star, w, b, f)


@njit(**JIT)
def _vacuum_result(side_l, u_l, side_r, u_r, has_left, has_right, iterations, memo_l,
                   memo_r):
    """(3.15): both borders at P* = 0 (the sides' memos: :func:`_curve_at`)."""
    u_left = math.nan
    u_right = math.nan
    v_left = math.nan
    v_right = math.nan
    c_left = 0.0
    c_right = 0.0
    w_left = 0.0
    w_right = 0.0
    kind_left = NO_WAVE
    kind_right = NO_WAVE
    row_left = acoustic_row(side_l[S_C])
    row_right = acoustic_row(side_r[S_C])
    if has_left:
        u_left, v_left, c_left, w_left, kind_left, row_left = _free_border_from(
            side_l, u_l, MATERIAL_LEFT, memo_l)
    if has_right:
        u_right, v_right, c_right, w_right, kind_right, row_right = _free_border_from(
            side_r, u_r, MATERIAL_RIGHT, memo_r)
    if not has_left:
        u_left = u_right
    if not has_right:
        u_right = u_left
    return NodeSolution(OK, 1, 0.0, u_left, u_right, v_left, v_right, c_left, c_right,
                        w_left, w_right, kind_left, kind_right, iterations, row_left, row_right)


@njit(**JIT)
def _failure(status, iterations):
    nan = math.nan
    row = (nan, nan, nan, nan)
    return NodeSolution(status, 0, nan, nan, nan, nan, nan, nan, nan, nan, nan, NO_WAVE, NO_WAVE,
                        iterations, row, row)


#: The memo of an MGR side's last wave-curve evaluation (:func:`_curve_at`) before the
#: first: (P, the (f, df/dP, V*, C*, kind, speeds a-d, e*) of :func:`mg_star` there, the
#: plastic isentrope's state at the reference volume (:data:`NO_REF`: not yet known)).
NO_MEMO = (math.nan, (math.nan, math.nan, math.nan, math.nan, NO_WAVE, math.nan, math.nan,
                      math.nan, math.nan, math.nan), NO_REF)


@njit(**INLINE)
def _mg_star_at(side, P, memo):
    """The memo (:data:`NO_MEMO`) of an MGR side at P: the memo itself if it was taken at
    P, else :func:`mg_star` with what the memo knows (a release's isentrope then starts
    near its star volume: :func:`mg_star_from`)."""
    if P == memo[0]:
        return memo
    r = memo[1]
    V_w, P_w, c2_w = mg_warm_start(side, memo[0], r[2], r[3], r[4], r[1])
    star, ref = mg_star_from(side, P, V_w, P_w, c2_w, memo[2])
    return P, star, ref


@njit(**INLINE)
def _first_memo(side, P, mg):
    """The memo (:data:`NO_MEMO`) of a side before its first evaluation at P: for an MGR
    side released there, with its plastic isentrope's state at the reference volume
    (:func:`mg_reference`), which later releases start from or integrate on from."""
    if mg and side[S_PHASE] == MG_SIDE and P < side[S_P]:
        return NO_MEMO[0], NO_MEMO[1], mg_reference(side)
    return NO_MEMO


@njit(**INLINE)
def _curve_at(side, P, memo, mg):
    """(f, df/dP, memo) of a side at P (:func:`wave_curve`); an MGR side's evaluation
    starts from the memo of its last and becomes the new memo, the paper's sides leave it
    alone. ``mg`` False (no MGR side in the problem) skips the test."""
    if mg and side[S_PHASE] == MG_SIDE:
        memo = _mg_star_at(side, P, memo)
        return memo[1][0], memo[1][1], memo
    f, df = wave_curve(side, P)
    return f, df, memo


@njit(**INLINE)
def _waves_at(side, P, memo, mg):
    """:func:`side_waves` of a side at P, an MGR side's from its memo (:func:`_curve_at`)."""
    if mg and side[S_PHASE] == MG_SIDE:
        r = _mg_star_at(side, P, memo)[1]
        return r[2], r[3], r[4], r[5], r[6], r[7], r[8]
    return side_waves(side, P)


@njit(**INLINE)
def _residual(side_l, side_r, du, P, memo_l, memo_r, mg):
    """(F, F', f_l, f_r, f_l', f_r', memo_l, memo_r) of (3.18) at P (the memos of
    :func:`_curve_at`); inlined in the Newton loop."""
    fl, dfl, memo_l = _curve_at(side_l, P, memo_l, mg)
    fr, dfr, memo_r = _curve_at(side_r, P, memo_r, mg)
    return fl + fr + du, dfl + dfr, fl, fr, dfl, dfr, memo_l, memo_r


@njit(**JIT)
def _residual_call(side_l, side_r, du, P, memo_l, memo_r, mg):
    """:func:`_residual` as a call, for the rarely taken evaluations (the vacuum test
    F(p_v), the final state after a bracket stop): one inlined copy is enough."""
    return _residual(side_l, side_r, du, P, memo_l, memo_r, mg)


@njit(**INLINE)
def _kink_between(side, a, b):
    """True if a yield point (P_1, P_2) of the side, where f' jumps, lies in [a, b]."""
    lo = min(a, b)
    hi = max(a, b)
    return lo <= side[S_P1] <= hi or lo <= side[S_P2] <= hi


@njit(**INLINE)
def solve_node(params, row_l, V_l, u_l, P_l, tau_l, row_r, V_r, u_r, P_r, tau_r, p_v,
               p_guess):
    """Solve the Riemann problem between (V_l, u_l, P_l) and (V_r, u_r, P_r).

    ``tau_l``, ``tau_r`` are the sides' shear stresses, read for MGR sides only
    (:func:`emuscl.riemann.wavecurves.side_state`).

    ``p_v`` is the node's fracture/cavitation threshold (2.11); ``p_guess`` a starting
    pressure (nan: the acoustic estimate), e.g. the node's P* of the previous step; it is
    not used when the two states differ by less than ``WEAK_JUMP`` (relative), where
    the acoustic estimate is closer.

    The same valid state on both sides above p_v (a quiet region, most nodes of a run)
    gives P* = P with no waves here, inlined into the caller; every other problem goes
    to :func:`_solve_pair`.
    """
    if is_quiet_node(params, row_l, V_l, u_l, P_l, tau_l, row_r, V_r, u_r, P_r, tau_r, p_v):
        return quiet_solution(params, row_l, V_l, u_l, P_l, tau_l)
    return _solve_pair(params, row_l, V_l, u_l, P_l, tau_l, row_r, V_r, u_r, P_r, tau_r, p_v,
                       p_guess)


@njit(**INLINE)
def is_quiet_node(params, row_l, V_l, u_l, P_l, tau_l, row_r, V_r, u_r, P_r, tau_r, p_v):
    """True for the quiet case of :func:`solve_node`: the same valid state on both sides
    above p_v (an MGR side's shear too)."""
    if not (row_l >= 0 and row_l == row_r and V_l == V_r and u_l == u_r and P_l == P_r
            and P_l > p_v and state_is_valid(params, row_l, V_l, u_l, P_l, tau_l)):
        return False
    return tau_l == tau_r or not is_mie_gruneisen(params, row_l)


@njit(**INLINE)
def quiet_solution(params, row, V, u, P, tau):
    """The :class:`NodeSolution` of a quiet node (:func:`is_quiet_node`): P* = P, no
    waves, each side's row of (4.4) the characteristic relation at its sound speed.

    A caller that handles this case apart from :func:`_solve_pair` (the scheme's node
    loop) gets the solution's constants folded into its own code."""
    if is_mie_gruneisen(params, row):
        c_s = mg_sound_speed(params, row, V, P, tau)
        grp_row = acoustic_row(c_s)
        return NodeSolution(OK, 0, P, u, u, V, V, c_s, c_s, c_s, c_s, NO_WAVE, NO_WAVE, 0,
                            grp_row, grp_row)
    side = side_state(params, row, V, P, tau)
    v_star, c_star, kind, w, b, c, d = side_waves(side, P)
    grp_row = acoustic_row(side[S_C])
    return NodeSolution(OK, 0, P, u, u, v_star, v_star, c_star, c_star, side[S_C], side[S_C],
                        kind, kind, 0, grp_row, grp_row)


@njit(**JIT)
def _solve_pair(params, row_l, V_l, u_l, P_l, tau_l, row_r, V_r, u_r, P_r, tau_r, p_v,
                p_guess):
    """:func:`solve_node` for all but the quiet case: validity, vacuum sides, the first
    iterate (:func:`_start_pressure`), the root finding with its vacuum test
    (:func:`_find_root`) and the star state (:func:`_star_solution`)."""
    has_left = row_l >= 0
    has_right = row_r >= 0
    iterations = 0
    if has_left and not state_is_valid(params, row_l, V_l, u_l, P_l, tau_l):
        return _failure(INVALID_STATE, iterations)
    same = (row_l == row_r and V_l == V_r and u_l == u_r and P_l == P_r
            and (tau_l == tau_r or not is_mie_gruneisen(params, row_l)))
    if has_right and not same and not state_is_valid(params, row_r, V_r, u_r, P_r, tau_r):
        return _failure(INVALID_STATE, iterations)
    if not has_left and not has_right:
        row = (1.0, 1.0, 0.0, 0.0)  # no material: never used
        return NodeSolution(OK, 1, 0.0, 0.0, 0.0, math.nan, math.nan, 0.0, 0.0, 0.0, 0.0,
                            NO_WAVE, NO_WAVE, 0, row, row)
    # a vacuum side takes the other side's summary (unused but well-formed); one call
    # site each, as side_state is inlined
    row_a, V_a, P_a, tau_a = (row_l, V_l, P_l, tau_l) if has_left else (row_r, V_r, P_r, tau_r)
    side_l = side_state(params, row_a, V_a, P_a, tau_a)
    row_b, V_b, P_b, tau_b = (row_r, V_r, P_r, tau_r) if has_right else (row_l, V_l, P_l, tau_l)
    side_r = side_l if same else side_state(params, row_b, V_b, P_b, tau_b)  # same: <= p_v
    if not has_left or not has_right:
        return _vacuum_result(side_l, u_l, side_r, u_r, has_left, has_right, iterations,
                              NO_MEMO, NO_MEMO)

    if side_l[S_PHASE] == MG_SIDE or side_r[S_PHASE] == MG_SIDE:
        return _solve_sides(side_l, side_r, u_l, u_r, P_l, P_r, p_v, p_guess, True)
    # the paper's sides: a copy without the MGR memos (constant, folded away)
    return _solve_sides(side_l, side_r, u_l, u_r, P_l, P_r, p_v, p_guess, False)


@njit(**INLINE)
def _solve_sides(side_l, side_r, u_l, u_r, P_l, P_r, p_v, p_guess, mg):
    """:func:`_solve_pair` between two material sides: the first iterate
    (:func:`_start_pressure`), the root with its vacuum test (:func:`_find_root`) and the
    star state (:func:`_star_solution`). ``mg`` False when neither side is an MGR side:
    the memos (:func:`_curve_at`), which only an MGR side reads, then stay
    :data:`NO_MEMO`, and the compiler drops them from the Newton loop."""
    du = u_r - u_l
    scale = max(abs(P_l), abs(P_r), abs(p_v), 1.0)
    P = _start_pressure(P_l, P_r, side_l[S_C], side_r[S_C], du, p_v, p_guess, scale)
    outcome, P, fl, fr, iterations, memo_l, memo_r = _find_root(side_l, side_r, u_l, u_r, du,
                                                                p_v, P, scale, mg)
    if outcome == ROOT_VACUUM:
        return _vacuum_result(side_l, u_l, side_r, u_r, True, True, iterations, memo_l,
                              memo_r)
    if outcome == ROOT_INVALID:
        return _failure(INVALID_STATE, iterations)
    if outcome == ROOT_NOT_CONVERGED:
        return _failure(NOT_CONVERGED, iterations)
    return _star_solution(side_l, side_r, u_l, u_r, P, fl, fr, iterations, memo_l, memo_r,
                          mg)


@njit(**INLINE)
def _start_pressure(P_l, P_r, c_l, c_r, du, p_v, p_guess, scale):
    """The first iterate of :func:`_find_root`, above p_v.

    The acoustic estimate errs by O(jump^2): between nearly equal states (a smooth
    region at second order) it beats any guess; otherwise start from ``p_guess``."""
    jump = (abs(P_r - P_l) + 0.5 * (c_l + c_r) * abs(du)) / scale
    if math.isfinite(p_guess) and p_guess > p_v and jump > WEAK_JUMP:
        return p_guess
    P = (c_r * P_l + c_l * P_r - c_l * c_r * du) / (c_l + c_r)
    if not P > p_v:  # start above p_v: both sides may be in tension below it
        top = max(P_l, P_r)
        P = p_v + 0.5 * (min(top, p_v + scale) - p_v) if top > p_v else p_v + 0.5 * scale
    return P


@njit(**INLINE)
def _vacuum_test(side_l, side_r, du, p_v, memo_l, memo_r, mg):
    """F(p_v) of (3.18): a vacuum opens iff it is >= 0 (3.2); nan outside an EOS. With the
    sides' memos at p_v (:func:`_curve_at`)."""
    r = _residual_call(side_l, side_r, du, p_v, memo_l, memo_r, mg)
    return r[0], r[6], r[7]


@njit(**INLINE)
def _with_ref(memo, other, mg):
    """The memo with the reference-volume state of ``other`` if it has none (``mg``
    False: the memo, which only an MGR side reads)."""
    if not mg or math.isfinite(memo[2][3]):
        return memo
    return memo[0], memo[1], other[2]


@njit(**INLINE)
def _newton_error_negligible(side_l, side_r, P, P_new, P_prev, dF, dF_prev, fl, fr, dfl,
                             dfr, step, tolerance):
    """Whether Newton's error after ``step`` from P, |F''| step^2 / (2 F'), is below the
    tolerance, so that the step can be taken without a new evaluation (f_l, f_r follow
    to first order, an error of the same size).

    F'' is analytic for gas sides; otherwise it is measured between the last two
    iterates, unless a yield point, where F' jumps, lies in between (then unknown: nan,
    and the test fails)."""
    if math.isfinite(P_prev) and P != P_prev:
        curvature = abs(dF - dF_prev) / abs(P - P_prev)
        if _kink_between(side_l, P_prev, P_new) or _kink_between(side_r, P_prev, P_new):
            curvature = math.nan
    else:
        curvature = (curve_curvature(side_l, P, fl, dfl)
                     + curve_curvature(side_r, P, fr, dfr))
    return 0.5 * curvature * step * step <= 0.1 * tolerance * dF


@njit(**INLINE)
def _widen_or_bisect(P, lo, hi, scale):
    """The next iterate inside the bracket [lo, hi] without a secant: widen an open
    bracket, else bisect geometrically (P* may be orders below hi, a gas vacuum), from
    a zero lower end by 1e-3 hi, or arithmetically below zero."""
    if hi == math.inf:
        return P + 2.0 * (P - lo) + scale
    if lo > 0.0:
        return math.sqrt(lo * hi)
    if lo == 0.0:
        return 1e-3 * hi
    return 0.5 * (lo + hi)


@njit(**INLINE)
def _bracket_step(P, lo, hi, f_at_lo, f_at_hi, kept, scale):
    """The next iterate when Newton's leaves the bracket: (P_new, at_end).

    With F known at both ends, regula falsi, Illinois-weighted (``kept``: +n when lo was
    kept n times in a row, -n for hi): F has a kink at P_2 or at the state of a side on
    its yield line, where Newton overshoots. ``at_end`` is True when the secant through
    the ends rounds onto one of them: the root is within rounding of that end, P_new."""
    if hi < math.inf and math.isfinite(f_at_lo) and math.isfinite(f_at_hi):
        secant = hi - f_at_hi * (hi - lo) / (f_at_hi - f_at_lo)
        if secant >= hi or secant <= lo:
            return (hi if secant >= hi else lo), True
        w_lo = 0.5 if kept >= 2 else 1.0
        w_hi = 0.5 if kept <= -2 else 1.0
        a = f_at_lo * w_lo
        b = f_at_hi * w_hi
        P_new = (lo * b - hi * a) / (b - a)
        if not (lo < P_new < hi):
            P_new = 0.5 * (lo + hi)
        return P_new, False
    return _widen_or_bisect(P, lo, hi, scale), False


#: A bracket of the root narrower than this (relative to the pressure scale) after
#: MAX_ITERATIONS is accepted (its midpoint; see :func:`_find_root`).
NOISE_BRACKET = 1e-12

# Outcomes of :func:`_find_root`.
ROOT_FOUND, ROOT_VACUUM, ROOT_INVALID, ROOT_NOT_CONVERGED = range(4)


@njit(**INLINE)
def _find_root(side_l, side_r, u_l, u_r, du, p_v, P, scale, mg):
    """The root of F (3.18) above p_v from the first iterate P: Newton's method in a
    bracket [lo, hi] (see the module docstring). Returns (outcome, P*, f_l(P*), f_r(P*),
    iterations, memo_l, memo_r) with the memos of the sides' last evaluations
    (:func:`_curve_at`); the outcome is ``ROOT_VACUUM`` when F(p_v) >= 0.

    The vacuum test F(p_v) >= 0 is needed only until an iterate with F < 0 is found
    (F is increasing)."""
    lo = p_v
    lo_known = False
    hi = math.inf
    f_at_lo = math.nan
    f_at_hi = math.nan
    kept = 0  # Illinois: +n when lo was kept n times in a row, -n for hi
    evaluated = False  # fl, fr belong to the final P
    iterations = 0
    converged = False
    P_prev = math.nan  # the previous evaluated iterate and its F'
    dF_prev = math.nan
    fl = math.nan
    fr = math.nan
    memo_l = _first_memo(side_l, P, mg)
    memo_r = _first_memo(side_r, P, mg)
    for iterations in range(1, MAX_ITERATIONS + 1):
        F, dF, fl, fr, dfl, dfr, memo_l, memo_r = _residual(side_l, side_r, du, P, memo_l,
                                                            memo_r, mg)
        if not math.isfinite(F):
            hi = P
            P = 0.5 * (lo + P)
            P_prev = math.nan
            continue
        if F == 0.0:
            converged = True
            evaluated = True
            break
        if F < 0.0:
            lo = P
            f_at_lo = F
            lo_known = True
            kept = min(kept, 0) - 1
        else:
            hi = P
            f_at_hi = F
            kept = max(kept, 0) + 1
        P_new = P - F / dF
        # resolution in P: relative, plus the pressure change that moves u* by 1e-14 of
        # the velocity scale (tiny where F is steep, i.e. near a vacuum P* -> 0)
        u_scale = abs(u_l) + abs(u_r) + abs(fl) + abs(fr)
        tolerance = 1e-14 * abs(P) + 1e-14 * u_scale / dF + 1e-300
        step = P_new - P
        done = abs(step) <= tolerance  # a step below resolution: P is the root
        if not done and lo < P_new < hi and _newton_error_negligible(
                side_l, side_r, P, P_new, P_prev, dF, dF_prev, fl, fr, dfl, dfr, step,
                tolerance):
            fl += dfl * step
            fr += dfr * step
            P = P_new
            done = True
        if done:
            if not lo_known:  # ... unless F(p_v) >= 0 (then F > 0 here is rounding)
                f_lo, test_l, test_r = _vacuum_test(side_l, side_r, du, p_v, memo_l, memo_r, mg)
                if not math.isfinite(f_lo):
                    return ROOT_INVALID, P, fl, fr, iterations, memo_l, memo_r
                if f_lo >= 0.0:
                    return ROOT_VACUUM, P, fl, fr, iterations, test_l, test_r
            converged = True
            evaluated = True
            break
        P_prev = P
        dF_prev = dF
        if not (lo < P_new < hi) and not lo_known:
            f_lo, test_l, test_r = _vacuum_test(side_l, side_r, du, p_v, memo_l, memo_r, mg)
            if not math.isfinite(f_lo):
                return ROOT_INVALID, P, fl, fr, iterations, memo_l, memo_r
            if f_lo >= 0.0:
                return ROOT_VACUUM, P, fl, fr, iterations, test_l, test_r
            memo_l = _with_ref(memo_l, test_l, mg)
            memo_r = _with_ref(memo_r, test_r, mg)
            lo_known = True
            f_at_lo = f_lo
        if not (lo < P_new < hi):
            P_new, at_end = _bracket_step(P, lo, hi, f_at_lo, f_at_hi, kept, scale)
            if at_end:
                P = P_new
                converged = True
                break
        if hi - lo <= tolerance and lo_known:
            P = P_new
            converged = True
            break
        P = P_new
    if not converged and lo_known and hi - lo <= NOISE_BRACKET * scale:
        # the bracket is below the resolution of the wave curves (a Mie-Grueneisen side
        # near its reference state: its energy from (V, P) carries the rounding of
        # rho0 c0^2 mu): its midpoint is the root
        P = 0.5 * (lo + hi)
        converged = True
        evaluated = False
    if not converged:
        return ROOT_NOT_CONVERGED, P, fl, fr, iterations, memo_l, memo_r
    if not evaluated:
        F, dF, fl, fr, dfl, dfr, memo_l, memo_r = _residual_call(side_l, side_r, du, P,
                                                                 memo_l, memo_r, mg)
    return ROOT_FOUND, P, fl, fr, iterations, memo_l, memo_r


@njit(**INLINE)
def _star_solution(side_l, side_r, u_l, u_r, P, fl, fr, iterations, memo_l, memo_r, mg):
    """The :class:`NodeSolution` at the root P of (3.18), f_l(P) and f_r(P) known: u*
    (3.19), the star states and the waves (an MGR side's from the memo of its last
    evaluation, :func:`_curve_at`); a side without a wave reports its sound speed as its
    leading speed."""
    u_star = 0.5 * ((u_l - fl) + (u_r + fr))
    v_left, c_left, kind_left, w_left, b_left, c, d = _waves_at(side_l, P, memo_l, mg)
    v_right, c_right, kind_right, w_right, b_right, c, d = _waves_at(side_r, P, memo_r, mg)
    if kind_left == NO_WAVE:
        w_left = side_l[S_C]
    if kind_right == NO_WAVE:
        w_right = side_r[S_C]
    row_left = side_row(side_l, kind_left, P, v_left, c_left, w_left, b_left, fl)
    row_right = side_row(side_r, kind_right, P, v_right, c_right, w_right, b_right, fr)
    return NodeSolution(OK, 0, P, u_star, u_star, v_left, v_right, c_left, c_right, w_left,
                        w_right, kind_left, kind_right, iterations, row_left, row_right)


@njit(**INLINE)
def is_gas_pair(params, row_l, row_r):
    """True when both sides of a node are ideal gas (no vacuum side): the pairs
    :func:`solve_gas_pair` takes."""
    return (row_l >= 0 and row_r >= 0 and int(params[row_l, PHASE]) == GAS
            and int(params[row_r, PHASE]) == GAS)


@njit(**JIT)
def _declined():
    """What :func:`solve_gas_pair` returns for a problem it leaves to :func:`solve_node`."""
    return False, _failure(NOT_CONVERGED, 0)


@njit(**INLINE)
def solve_gas_pair(params, row_l, V_l, u_l, P_l, row_r, V_r, u_r, P_r, p_v, p_guess):
    """:func:`solve_node` between two ideal-gas sides (:func:`is_gas_pair`, not quiet)
    whose first iterate of (3.18) is accepted: returns (True, the :class:`NodeSolution`)
    then, else (False, a placeholder) and the caller solves the node with
    :func:`solve_node`.

    The same operations as :func:`_solve_pair`, :func:`_find_root`'s first pass and
    :func:`_star_solution` for two gas sides, with each side's summary (3.13) held as
    four numbers (V_s, P_s, C_s, gamma) instead of the side tuple: the result is the
    general solver's bit for bit. Declined (the general solver decides): an invalid
    state, the same state on both sides, a non-finite F at the first iterate, a first
    step that is neither below the resolution nor with a negligible Newton error, and a
    vacuum test F(p_v) >= 0 (3.2) or not finite."""
    if not (math.isfinite(V_l) and math.isfinite(u_l) and math.isfinite(P_l)) or V_l <= 0.0:
        return _declined()
    if not (math.isfinite(V_r) and math.isfinite(u_r) and math.isfinite(P_r)) or V_r <= 0.0:
        return _declined()
    if not (P_l > 0.0 and P_r > 0.0):
        return _declined()
    if row_l == row_r and V_l == V_r and u_l == u_r and P_l == P_r:
        return _declined()
    gamma_l = params[row_l, GAMMA]
    gamma_r = params[row_r, GAMMA]
    c_l = math.sqrt(gamma_l * P_l / V_l)  # side_state's C_s (P > 0)
    c_r = math.sqrt(gamma_r * P_r / V_r)
    du = u_r - u_l
    scale = max(abs(P_l), abs(P_r), abs(p_v), 1.0)
    P = _start_pressure(P_l, P_r, c_l, c_r, du, p_v, p_guess, scale)
    # _find_root's first pass: lo = p_v, hi = inf, no previous iterate
    fl, dfl = gas_curve(V_l, P_l, c_l, gamma_l, P)
    fr, dfr = gas_curve(V_r, P_r, c_r, gamma_r, P)
    F = fl + fr + du
    dF = dfl + dfr
    if not math.isfinite(F):
        return _declined()
    if F != 0.0:
        lo = p_v
        hi = math.inf
        lo_known = False
        if F < 0.0:
            lo = P
            lo_known = True
        else:
            hi = P
        P_new = P - F / dF
        u_scale = abs(u_l) + abs(u_r) + abs(fl) + abs(fr)
        tolerance = 1e-14 * abs(P) + 1e-14 * u_scale / dF + 1e-300
        step = P_new - P
        done = abs(step) <= tolerance
        if not done and lo < P_new < hi:
            curvature = (gas_curvature(P_l, c_l, gamma_l, P, fl, dfl)
                         + gas_curvature(P_r, c_r, gamma_r, P, fr, dfr))
            if 0.5 * curvature * step * step <= 0.1 * tolerance * dF:
                fl += dfl * step
                fr += dfr * step
                P = P_new
                done = True
        if not done:
            return _declined()
        if not lo_known:
            f_lo = (gas_curve(V_l, P_l, c_l, gamma_l, p_v)[0]
                    + gas_curve(V_r, P_r, c_r, gamma_r, p_v)[0] + du)
            if not (math.isfinite(f_lo) and f_lo < 0.0):
                return _declined()
    # _star_solution
    u_star = 0.5 * ((u_l - fl) + (u_r + fr))
    v_left, c_left, kind_left, w_left, b_left, c, d = gas_waves(V_l, P_l, c_l, gamma_l, P)
    v_right, c_right, kind_right, w_right, b_right, c, d = gas_waves(V_r, P_r, c_r, gamma_r, P)
    if kind_left == NO_WAVE:
        w_left = c_l
    if kind_right == NO_WAVE:
        w_right = c_r
    row_left = gas_side_row(c_l, P_l, kind_left, P, c_left, fl)
    row_right = gas_side_row(c_r, P_r, kind_right, P, c_right, fr)
    return True, NodeSolution(OK, 0, P, u_star, u_star, v_left, v_right, c_left, c_right,
                              w_left, w_right, kind_left, kind_right, 1, row_left, row_right)


@njit(**JIT)
def solve_side_given_pressure(params, row, V, u, P, tau, P_star, sign):
    """One-sided problem with the star pressure prescribed (pressure boundary).

    The material lies on side ``sign`` of the node: MATERIAL_RIGHT (+1.0, u* = u + f) or
    MATERIAL_LEFT (-1.0, u* = u - f). Returns (status, u_star, V_star, C_star, W_lead,
    GRP row).
    """
    nan = math.nan
    if not state_is_valid(params, row, V, u, P, tau):
        return INVALID_STATE, nan, nan, nan, nan, (nan, nan, nan, nan)
    side = side_state(params, row, V, P, tau)
    f, df = wave_curve(side, P_star)
    v_star, c_star, kind, w, b, c, d = side_waves(side, P_star)
    if kind == NO_WAVE:
        w = side[S_C]
    return OK, u + sign * f, v_star, c_star, w, side_row(side, kind, P_star, v_star, c_star, w,
                                                        b, f)


@njit(**JIT)
def solve_side_given_velocity(params, row, V, u, P, tau, u_star, sign, p_floor):
    """One-sided problem with the star velocity prescribed (wall, piston).

    Solves u* = u + sign f(P*) for P* > p_floor. If even P* = p_floor cannot hold the
    material (it moves away from the piston faster), the material separates: status
    OK with P* = nan and the free-surface velocity returned in place of u*.
    Returns (status, P_star, u_material, V_star, C_star, W_lead, iterations, GRP row).
    """
    nan = math.nan
    if not state_is_valid(params, row, V, u, P, tau):
        return INVALID_STATE, nan, nan, nan, nan, nan, 0, (nan, nan, nan, nan)
    side = side_state(params, row, V, P, tau)
    target = sign * (u_star - u)
    lo = p_floor
    f_lo, df_lo = wave_curve(side, lo)
    if f_lo >= target:
        f0, df0 = wave_curve(side, 0.0)
        v_star, c_star, kind, w, b, c, d = side_waves(side, 0.0)
        return (OK, math.nan, u + sign * f0, v_star, c_star, w, 0,
                side_row(side, kind, 0.0, v_star, c_star, w, b, f0))
    hi = math.inf
    c_s = side[S_C]
    scale = max(abs(P), abs(p_floor), 1.0)
    P_star = P + c_s * (target)
    if not P_star > lo:
        P_star = lo + 0.5 * (min(P, lo + scale) - lo) if P > lo else lo + scale
    converged = False
    iterations = 0
    for iterations in range(1, MAX_ITERATIONS + 1):
        f, df = wave_curve(side, P_star)
        g = f - target
        if not math.isfinite(g):
            hi = P_star
            P_star = 0.5 * (lo + P_star)
            continue
        if g == 0.0:
            converged = True
            break
        if g < 0.0:
            lo = P_star
        else:
            hi = P_star
        P_new = P_star - g / df
        tolerance = 1e-14 * abs(P_star) + 1e-14 * (abs(u) + abs(u_star) + abs(f)) / df + 1e-300
        if abs(P_new - P_star) <= tolerance:
            P_star = P_new if lo <= P_new <= hi else P_star
            converged = True
            break
        if not (lo < P_new < hi):
            P_new = _widen_or_bisect(P_star, lo, hi, scale)
        if hi - lo <= tolerance:
            P_star = P_new
            converged = True
            break
        P_star = P_new
    if not converged:
        return NOT_CONVERGED, nan, nan, nan, nan, nan, iterations, (nan, nan, nan, nan)
    v_star, c_star, kind, w, b, c, d = side_waves(side, P_star)
    if kind == NO_WAVE:
        w = c_s
    return (OK, P_star, u_star, v_star, c_star, w, iterations,
            side_row(side, kind, P_star, v_star, c_star, w, b, target))
