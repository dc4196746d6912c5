"""One E-MUSCL step over the whole grid (Section 5, (5.1)-(5.9)).

The steps (i)-(vi) of the paper's summary (before them, the faces of gas cells next to
an open vacuum are set by :func:`emuscl.scheme.gasborder.gas_border_faces`):

1. face states of every cell from its averages and slopes (5.2), on the cell's own
   p-V curve for solid and water ("V* and P* related by (2.5)");
2. the node Riemann problems (3.14)-(3.19) with the node threshold p_v (2.11); a
   vacuum opens where (3.2)/(5.3a) holds, an open vacuum narrower than its band
   (epsilon; at a crack that has opened before, its contact band
   :func:`emuscl.scheme.fracture.contact_band`) is treated as closed again (its slabs
   collide: the Riemann problem decides);
3. the GRP time derivatives (4.4)-(4.7) (order 2 only), in the same loop over nodes;
4. the time step (5.10)-(5.12), see :mod:`emuscl.scheme.timestep` (its last check leaves
   the time-averaged node values (5.1d,e) of the step);
5. Tuler-Butcher damage (5.3b), the conservative update (5.1) with the time-averaged
   node values (5.1d,e) and the cell pressures (5.4)-(5.6);
6. in one pass: the node positions (5.7), the new slopes (5.2c) from the time-averaged
   node values, limited by van Leer's monotonicity algorithm (5.8) and the density
   lower bound (5.9), and the face states (5.2a,b) of the next step.

``order = 1`` keeps every slope and time derivative zero: the first-order Godunov
scheme of the paper's Fig. 5 (except the slopes of a gas cell beside a gas border cell,
:mod:`emuscl.scheme.gasborder`). Five loops over the grid per step, each parallel above
the thread threshold (:func:`advance`).
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..eos import (
    NO_STATE_CURVE, curve_of_state, curve_volume, minimum_pressure, water_volume,
)
from ..jit import INLINE, JIT, loop_kernels, pick_loop
from ..materials import GAS, P_V, PHASE, SOLID, TB_K, WATER
from ..mie_gruneisen import is_mie_gruneisen
from ..riemann.exact import (
    MATERIAL_LEFT, MATERIAL_RIGHT, OK, is_gas_pair, is_quiet_node, quiet_solution,
    solve_gas_pair, solve_node,
)
from ..riemann.grp import border_velocity_derivative, node_time_derivatives
from .boundary import free_surface, solve_boundary
from .events import record_event
from .fracture import (
    contact_band, contact_tension, curve_threshold_volume, damage_rate, has_fatigue,
    node_threshold, threshold_volume,
)
from .geometry import area, border_velocity_source, node_sources, side_shear
from .gasborder import beside_gas_border_cell, gas_border_faces
from .limiter import (
    LIMITER_ADAPTIVE, LIMITER_PAPER, PAPER_BOUND, adaptive_bounds, bounded_van_leer,
)
from .mgcurve import curve_state, limit_volume
from .grid import (
    BC_PRESSURE, BK_GEOMETRY, BK_GRAVITY, BK_LEFT, BK_LIMITER, BK_RIGHT, C_DM, C_HG, C_P, C_SP, C_SU, C_SV, C_TAU, C_U, C_V, CAUSE_RIEMANN, CAUSE_TULER_BUTCHER,
    CI_ROW, D_INDEX, D_WHAT, EVENT_CLOSE, EVENT_OPEN, F_PL, F_PR, F_TL, F_TR, F_UL, F_UR, F_VL, F_VR,
    FAILED_NODE, GEOMETRY_PLANAR, MARK_CLOSED, MARK_NONE, MARK_OPENED, N_AVG_P, N_AVG_U_MINUS, N_AVG_U_PLUS,
    N_AVG_V_MINUS, N_AVG_V_PLUS, N_CM, N_CP, N_DAMAGE, N_PGUESS, N_PS, N_PT, N_PV, N_USM,
    N_USP, N_UTM, N_UTP, N_VM, N_VP, N_XM, N_XP, NI_CAUSE, NI_CRACKED, NI_EVENT, NI_ITER,
    NI_STATUS, NI_TB, NI_VAC, STEP_DT_COLLAPSED, STEP_OK, STEP_RIEMANN_FAILED, TB_CRACKED,
    TB_OPENED, TB_UNBONDED, TB_UNBONDED_OPENED,
)
from .timestep import cell_mass, cfl_bound, choose_time_step, node_cfl_bound
from .update import update_cells, update_cells_parallel

@njit(**INLINE)
def gas_face_volume(V, dV, half):
    """V at the face ``half`` (-1/2 left, +1/2 right) of a gas cell: linear in its slope."""
    return V + half * dV


@njit(**JIT)
def condensed_face_volumes(params, row, V, P, P_left, P_right, curve):
    """The volumes of a water or solid cell's faces at P_left and P_right on its own p-V
    curve through (V, P), the curve summarised once: ``curve``, a
    solid's :func:`emuscl.eos.curve_of_state` if already taken, else NO_STATE_CURVE."""
    if int(params[row, PHASE]) == WATER:
        return water_volume(params, row, P_left), water_volume(params, row, P_right)
    if math.isnan(curve[0]):
        curve = curve_of_state(params, row, V, P)
    return curve_volume(V, curve, P_left - P), curve_volume(V, curve, P_right - P)


@njit(**INLINE)
def _face_ok(params, row, V, P):
    return _face_ok_of(params, row, int(params[row, PHASE]), V, P)


@njit(**INLINE)
def _face_ok_of(params, row, phase, V, P):
    """A face state inside the EOS of row ``row`` (of phase ``phase``)."""
    if not (V > 0.0 and math.isfinite(V) and math.isfinite(P)):
        return False
    if phase == GAS:
        return P > 0.0
    return P > minimum_pressure(params, row)


@njit(**JIT)
def _mie_gruneisen_faces(params, row, V, P, tau, dP):
    """(V_l, tau_l, V_r, tau_r, ok) of a Mie-Grueneisen cell's faces at P -+ dP/2 on its
    own curve (:func:`emuscl.scheme.mgcurve.curve_state`); ``ok`` False when a face
    leaves the EOS (beyond the Hugoniot limit, or below the lowest cold pressure)."""
    if dP == 0.0:
        return V, tau, V, tau, True
    pl = P - 0.5 * dP
    pr = P + 0.5 * dP
    vl, tl = curve_state(params, row, V, P, tau, pl)
    vr, tr = curve_state(params, row, V, P, tau, pr)
    v_min = limit_volume(params, row)
    ok = (vl > v_min and vr > v_min and _face_ok(params, row, vl, pl)
          and _face_ok(params, row, vr, pr))
    return vl, tl, vr, tr, ok


@njit(**INLINE)
def cell_faces(params, cell_f, cell_i, faces, j, plain):
    """Face states (5.2a,b) of cell j; a cell whose faces would leave its EOS falls back
    to zero slopes. ``plain`` True: the grid has no gravity and no Mie-Grueneisen cell
    (:func:`is_plain_grid`), so C_HG is 0 and the faces' shear rows, read for
    Mie-Grueneisen sides only, are left as they are."""
    cell_faces_on(params, cell_f, cell_i, faces, j, plain, NO_STATE_CURVE)


@njit(**INLINE)
def cell_faces_on(params, cell_f, cell_i, faces, j, plain, curve):
    """:func:`cell_faces` with ``curve``, the cell's :func:`emuscl.eos.curve_of_state`
    if already taken (a solid), else NO_STATE_CURVE."""
    row = cell_i[CI_ROW, j]
    cell_faces_of(params, cell_f, faces, j, plain, curve, row, int(params[row, PHASE]))


@njit(**INLINE)
def cell_faces_of(params, cell_f, faces, j, plain, curve, row, phase):
    """:func:`cell_faces_on` of cell j with its material row and that row's phase read
    already (the stores of a pass could alias the material table, so the compiler
    would read them again)."""
    V = cell_f[C_V, j]
    u = cell_f[C_U, j]
    P = cell_f[C_P, j]
    tau = 0.0 if plain else cell_f[C_TAU, j]
    dV = cell_f[C_SV, j]
    du = cell_f[C_SU, j]
    dP = cell_f[C_SP, j]
    hg = 0.0 if plain else cell_f[C_HG, j]
    if hg != 0.0:  # the hydrostatic reconstruction (docs/theory.md, "Gravity")
        dP = dP + 2.0 * hg
    pl = P - 0.5 * dP
    pr = P + 0.5 * dP
    tl = tau
    tr = tau
    if not plain and is_mie_gruneisen(params, row):
        vl, tl, vr, tr, ok = _mie_gruneisen_faces(params, row, V, P, tau, dP)
    else:
        vl = V
        vr = V
        if dP != 0.0 or dV != 0.0:
            if phase == GAS:
                vl = gas_face_volume(V, dV, -0.5)
                vr = gas_face_volume(V, dV, 0.5)
            else:
                vl, vr = condensed_face_volumes(params, row, V, P, pl, pr, curve)
        ok = (_face_ok_of(params, row, phase, vl, pl)
              and _face_ok_of(params, row, phase, vr, pr))
    if not ok:
        cell_f[C_SV, j] = 0.0
        cell_f[C_SU, j] = 0.0
        cell_f[C_SP, j] = 0.0
        vl = V
        vr = V
        pl = P - hg
        pr = P + hg
        tl = tau
        tr = tau
        du = 0.0
    if not plain:
        faces[F_TL, j] = tl
        faces[F_TR, j] = tr
    faces[F_VL, j] = vl
    faces[F_UL, j] = u - 0.5 * du
    faces[F_PL, j] = pl
    faces[F_VR, j] = vr
    faces[F_UR, j] = u + 0.5 * du
    faces[F_PR, j] = pr


def _reconstruct_faces(params, cell_f, cell_i, faces):
    """Face states (5.2a,b) of every cell (:func:`cell_faces`)."""
    for j in prange(cell_f.shape[1]):
        if j < 0:  # never (see emuscl.jit.loop_kernels)
            continue
        cell_faces(params, cell_f, cell_i, faces, j, False)


reconstruct_faces, reconstruct_faces_parallel = loop_kernels(_reconstruct_faces)


@njit(**INLINE)
def solve_interior_node(params, cell_f, cell_i, node_f, node_i, faces, i, order, eps, cfl,
                        step_rule, dt_max, geometry, solids, mg):
    """:func:`_solve_interior_nodes` at node i: returns (1 if the node set NI_STATUS or
    NI_EVENT else 0, the step bound (5.10) of its two slab ends, at most ``dt_max``).

    ``solids``, ``mg``: whether the grid has solid, and Mie-Grueneisen, materials
    (:func:`grid_materials`); without, the node's crack state and its faces' shear
    (read for Mie-Grueneisen sides only) are not read: the threshold (2.11) and the
    contact band of fluids do not depend on them."""
    row_l = cell_i[CI_ROW, i - 1]
    row_r = cell_i[CI_ROW, i]
    vl = faces[F_VR, i - 1]
    ul = faces[F_UR, i - 1]
    pl = faces[F_PR, i - 1]
    tl = faces[F_TR, i - 1] if mg else 0.0
    vr = faces[F_VL, i]
    ur = faces[F_UL, i]
    pr = faces[F_PL, i]
    tr = faces[F_TL, i] if mg else 0.0
    p_v = node_threshold(params, row_l, row_r, solids and node_i[NI_CRACKED, i] != 0)
    band = contact_band(params, cell_f, cell_i, node_i, i, eps) if solids else eps
    if band != eps and node_i[NI_VAC, i] == 0 and node_i[NI_TB, i] != TB_UNBONDED_OPENED:
        p_v = -contact_tension(params, cell_f, cell_i, i)  # the closed faces of a crack
    if node_f[N_PV, i] != p_v:  # a read is cheaper than a write that changes nothing
        node_f[N_PV, i] = p_v
    # the gap is read only where it matters: an open vacuum, or one that opens
    if node_i[NI_VAC, i] != 0 and node_f[N_XP, i] - node_f[N_XM, i] > band:
        status_l, u_l, v_l, c_l, w_l, row_grp_l = free_surface(params, row_l, vl, ul, pl, tl,
                                                               MATERIAL_LEFT)
        status_r, u_r, v_r, c_r, w_r, row_grp_r = free_surface(params, row_r, vr, ur, pr, tr,
                                                               MATERIAL_RIGHT)
        if status_l != OK or status_r != OK:
            node_i[NI_STATUS, i] = status_l if status_l != OK else status_r
            return 1, dt_max
        node_f[N_USM, i] = u_l
        node_f[N_USP, i] = u_r
        node_f[N_PS, i] = 0.0
        node_f[N_VM, i] = v_l
        node_f[N_VP, i] = v_r
        node_f[N_CM, i] = c_l
        node_f[N_CP, i] = c_r
        node_i[NI_ITER, i] = 0
        ut_l = 0.0
        ut_r = 0.0
        if order == 2:
            a_l = area(geometry, node_f[N_XM, i])
            a_r = area(geometry, node_f[N_XP, i])
            ut_l = border_velocity_derivative(
                row_grp_l, a_l * cell_f[C_SU, i - 1] / cell_f[C_DM, i - 1],
                a_l * cell_f[C_SP, i - 1] / cell_f[C_DM, i - 1], MATERIAL_LEFT)
            ut_r = border_velocity_derivative(
                row_grp_r, a_r * cell_f[C_SU, i] / cell_f[C_DM, i],
                a_r * cell_f[C_SP, i] / cell_f[C_DM, i], MATERIAL_RIGHT)
            if geometry != GEOMETRY_PLANAR:
                g_l, h_l = side_shear(params, row_l, cell_f, i - 1)
                g_r, h_r = side_shear(params, row_r, cell_f, i)
                ut_l += border_velocity_source(geometry, node_f[N_XM, i], c_l, v_l, u_l,
                                               MATERIAL_LEFT, g_l, h_l)
                ut_r += border_velocity_source(geometry, node_f[N_XP, i], c_r, v_r, u_r,
                                               MATERIAL_RIGHT, g_r, h_r)
        node_f[N_UTM, i] = ut_l
        node_f[N_UTP, i] = ut_r
        node_f[N_PT, i] = 0.0
        bound = cfl_bound(dt_max, cfl, step_rule, cell_mass(cell_f, node_f, i - 1, geometry),
                          w_l)
        return 0, cfl_bound(bound, cfl, step_rule, cell_mass(cell_f, node_f, i, geometry), w_r)
    if is_quiet_node(params, row_l, vl, ul, pl, tl, row_r, vr, ur, pr, tr, p_v):
        # its own copy of the rest, with the quiet solution's constants folded in
        return store_node_solution(params, cell_f, cell_i, node_f, node_i, i, order, eps,
                                   cfl, step_rule, dt_max, geometry, band,
                                   quiet_solution(params, row_l, vl, ul, pl, tl))
    accepted = False
    if is_gas_pair(params, row_l, row_r):  # the common case of a gas grid: one iterate
        accepted, res = solve_gas_pair(params, row_l, vl, ul, pl, row_r, vr, ur, pr, p_v,
                                       node_f[N_PGUESS, i])
    if not accepted:
        res = solve_node(params, row_l, vl, ul, pl, tl, row_r, vr, ur, pr, tr, p_v,
                         node_f[N_PGUESS, i])
    if res.status != OK:
        node_i[NI_STATUS, i] = res.status
        return 1, dt_max
    return store_node_solution(params, cell_f, cell_i, node_f, node_i, i, order, eps, cfl,
                               step_rule, dt_max, geometry, band, res)


@njit(**INLINE)
def store_node_solution(params, cell_f, cell_i, node_f, node_i, i, order, eps, cfl,
                        step_rule, dt_max, geometry, band, res):
    """The rest of :func:`solve_interior_node` once node i's Riemann problem is solved
    (``res``, a :class:`emuscl.riemann.exact.NodeSolution` with status OK): the star
    values, a vacuum that opens or closes, the GRP time derivatives (4.4)-(4.7) and the
    step bound (5.10). Returns as :func:`solve_interior_node`."""
    marked = 0
    row_l = cell_i[CI_ROW, i - 1]
    row_r = cell_i[CI_ROW, i]
    node_f[N_USM, i] = res.u_star_left
    node_f[N_USP, i] = res.u_star_right
    node_f[N_PS, i] = res.p_star
    node_f[N_VM, i] = res.v_star_left
    node_f[N_VP, i] = res.v_star_right
    node_f[N_CM, i] = res.c_star_left
    node_f[N_CP, i] = res.c_star_right
    node_i[NI_ITER, i] = res.iterations
    if res.vacuum != 0:
        # a crack's faces separating within its contact band stay a contact
        if node_i[NI_VAC, i] == 0 and (band == eps
                                       or node_f[N_XP, i] - node_f[N_XM, i] > band):
            node_i[NI_VAC, i] = 1
            tuler_butcher = node_i[NI_TB, i] == TB_CRACKED
            node_i[NI_CAUSE, i] = CAUSE_TULER_BUTCHER if tuler_butcher else CAUSE_RIEMANN
            if tuler_butcher:
                node_i[NI_TB, i] = TB_OPENED
            elif node_i[NI_TB, i] == TB_UNBONDED:
                node_i[NI_TB, i] = TB_UNBONDED_OPENED
            if int(params[row_l, PHASE]) == SOLID and int(params[row_r, PHASE]) == SOLID:
                node_i[NI_CRACKED, i] = 1
            node_i[NI_EVENT, i] = MARK_OPENED
            marked += 1
    elif node_i[NI_VAC, i] != 0:
        # closed: the slabs move together from now on; the residual offset
        # (below epsilon) stays, so every slab keeps width = V dm exactly
        node_i[NI_VAC, i] = 0
        node_i[NI_CAUSE, i] = CAUSE_RIEMANN
        node_i[NI_EVENT, i] = MARK_CLOSED
        marked += 1
    du_dt = 0.0
    dp_dt = 0.0
    flat = (cell_f[C_SU, i - 1] == 0.0 and cell_f[C_SP, i - 1] == 0.0
            and cell_f[C_SU, i] == 0.0 and cell_f[C_SP, i] == 0.0)  # (4.4) gives 0
    # an open vacuum here is narrower than its band (see above)
    a_node = area(geometry, node_f[N_XM, i])
    if order == 2 and res.vacuum == 0 and not flat:
        du_dt, dp_dt = node_time_derivatives(
            res.row_left, a_node * cell_f[C_SU, i - 1] / cell_f[C_DM, i - 1],
            a_node * cell_f[C_SP, i - 1] / cell_f[C_DM, i - 1],
            res.row_right, a_node * cell_f[C_SU, i] / cell_f[C_DM, i],
            a_node * cell_f[C_SP, i] / cell_f[C_DM, i])
    if order == 2 and res.vacuum == 0 and geometry != GEOMETRY_PLANAR:
        g_l, h_l = side_shear(params, row_l, cell_f, i - 1)
        g_r, h_r = side_shear(params, row_r, cell_f, i)
        du_src, dp_src = node_sources(geometry, node_f[N_XM, i], res.c_star_left,
                                      res.v_star_left, res.u_star_left, g_l, h_l,
                                      res.c_star_right, res.v_star_right,
                                      res.u_star_right, g_r, h_r)
        du_dt += du_src
        dp_dt += dp_src
    node_f[N_UTM, i] = du_dt
    node_f[N_UTP, i] = du_dt
    node_f[N_PT, i] = dp_dt
    return marked, node_cfl_bound(dt_max, cfl, step_rule,
                                  cell_mass(cell_f, node_f, i - 1, geometry), res.w_left,
                                  cell_mass(cell_f, node_f, i, geometry), res.w_right)


def _solve_interior_nodes(params, cell_f, cell_i, node_f, node_i, faces, order, eps, cfl,
                          step_rule, dt_max, events, diag, geometry):
    """Riemann problems at nodes 1..n-1 with vacuum opening and closing, their GRP
    time derivatives (4.4)-(4.7) (zero for order 1), and the step bound (5.10) of the
    slab ends at these nodes (at most ``dt_max``).

    Each node sets its star values; a node that fails sets NI_STATUS, one where a vacuum
    opens or closes NI_EVENT (MARK_OPENED, MARK_CLOSED), and both rows are zero again
    after the step. The nodes are independent; failures and vacuum events are gathered afterwards
    in node order (:func:`_gather_nodes`), so the outcome does not depend on the number
    of threads.

    A crack that has opened before holds, while closed, the tension of
    :func:`emuscl.scheme.fracture.contact_tension` (its threshold p_v is minus that; an
    unbonded layer interface, ``TB_UNBONDED_OPENED``, holds none: p_v = 0), and
    opens again as a vacuum (an event) only once its faces, separating, are further
    apart than its contact band. The borders of
    a vacuum narrower than its band that the Riemann problem keeps open move at their
    star velocities: their accelerations (4.6) could close it within
    the step against the solution at the node, and (5.12) would then cut the step to
    nothing. Returns (status, number of events, step bound).

    Off planar (``geometry``) the GRP sees the slopes in the local planar mass
    coordinate (times the node's area A(x)) and adds the geometric source of the
    pressure equation and a solid's hoop acceleration
    (:func:`emuscl.scheme.geometry.node_sources`); (5.10) uses each
    cell's local planar mass (:func:`emuscl.scheme.timestep.cell_mass`).

    The planar loop is a copy of its own (:func:`solve_interior_node` inlined with the
    constant ``GEOMETRY_PLANAR``: docs/kernels.md, "Planar loops")."""
    marked = 0  # nodes that set NI_STATUS or NI_EVENT
    dt_cfl = dt_max
    solids, mg = grid_materials(params)
    if geometry == GEOMETRY_PLANAR:
        for i in prange(1, node_f.shape[1] - 1):
            if i < 1:  # never (see emuscl.jit.loop_kernels)
                continue
            mark, bound = solve_interior_node(params, cell_f, cell_i, node_f, node_i, faces, i,
                                              order, eps, cfl, step_rule, dt_max,
                                              GEOMETRY_PLANAR, solids, mg)
            marked += mark
            dt_cfl = min(dt_cfl, bound)
    else:
        for i in prange(1, node_f.shape[1] - 1):
            if i < 1:  # never (see emuscl.jit.loop_kernels)
                continue
            mark, bound = solve_interior_node(params, cell_f, cell_i, node_f, node_i, faces, i,
                                              order, eps, cfl, step_rule, dt_max, geometry,
                                              solids, mg)
            marked += mark
            dt_cfl = min(dt_cfl, bound)
    if marked == 0:
        return STEP_OK, 0, dt_cfl
    status, n_events = _gather_nodes(node_i, events, diag)
    return status, n_events, dt_cfl


solve_interior_nodes, solve_interior_nodes_parallel = loop_kernels(_solve_interior_nodes)


@njit(**JIT)
def _gather_nodes(node_i, events, diag):
    """The first failed node, else the vacuum events in node order; clears both rows."""
    n_events = 0
    status = STEP_OK
    for i in range(1, node_i.shape[1] - 1):
        if node_i[NI_STATUS, i] != OK:
            if status == STEP_OK:
                diag[D_INDEX] = i
                diag[D_WHAT] = FAILED_NODE
                status = STEP_RIEMANN_FAILED
            node_i[NI_STATUS, i] = OK
        if node_i[NI_EVENT, i] != MARK_NONE:
            if status == STEP_OK:
                kind = EVENT_OPEN if node_i[NI_EVENT, i] == MARK_OPENED else EVENT_CLOSE
                n_events = record_event(events, n_events, i, kind, node_i[NI_CAUSE, i])
            node_i[NI_EVENT, i] = MARK_NONE
    return status, n_events


def _accumulate_damage(params, cell_f, cell_i, node_f, node_i, dt):
    """Tuler-Butcher sum (5.3b) at the interior nodes of each solid from the mean cell
    pressure of the step's start; a node reaching K cracks (phi = 0 in (2.11))."""
    fatigue = False
    for row in range(params.shape[0]):
        fatigue = fatigue or has_fatigue(params, row, row)
    if not fatigue:
        return
    for i in prange(1, node_f.shape[1] - 1):
        if i < 1:  # never (see emuscl.jit.loop_kernels)
            continue
        row_l = cell_i[CI_ROW, i - 1]
        row_r = cell_i[CI_ROW, i]
        if node_i[NI_CRACKED, i] != 0 or not has_fatigue(params, row_l, row_r):
            continue
        mean_p = 0.5 * (cell_f[C_P, i - 1] + cell_f[C_P, i])
        node_f[N_DAMAGE, i] += damage_rate(params, row_l, mean_p) * dt
        if node_f[N_DAMAGE, i] >= params[row_l, TB_K]:
            node_i[NI_CRACKED, i] = 1
            node_i[NI_TB, i] = TB_CRACKED


accumulate_damage, accumulate_damage_parallel = loop_kernels(_accumulate_damage)


@njit(**JIT)
def _van_leer(raw, back, forward):
    """Van Leer's monotonicity algorithm (5.8)."""
    return bounded_van_leer(raw, back, forward, PAPER_BOUND)


@njit(**INLINE)
def new_cell_slopes(params, cell_f, cell_i, node_i, node_f, dt, order, faces, j, n, left_open,
                    right_open, geometry, limiter, plain):
    """:func:`_new_slopes` at cell j of n (``left_open``, ``right_open``: a pressure
    boundary at that end; ``limiter``: a code of :data:`emuscl.scheme.limiter.LIMITERS`;
    ``plain``: as in :func:`cell_faces`)."""
    node_f[N_XM, j] += node_f[N_AVG_U_MINUS, j] * dt
    node_f[N_XP, j] += node_f[N_AVG_U_PLUS, j] * dt
    if j == n - 1:
        node_f[N_XM, n] += node_f[N_AVG_U_MINUS, n] * dt
        node_f[N_XP, n] += node_f[N_AVG_U_PLUS, n] * dt
    curve = NO_STATE_CURVE
    row = cell_i[CI_ROW, j]
    phase = int(params[row, PHASE])  # read once: the pass's stores could alias params
    vac_left = node_i[NI_VAC, j] != 0 or (j == 0 and left_open)
    vac_right = node_i[NI_VAC, j + 1] != 0 or (j == n - 1 and right_open)
    if order != 2 and not beside_gas_border_cell(params, cell_i, node_f, j):
        if cell_f[C_SU, j] != 0.0 or cell_f[C_SP, j] != 0.0 or cell_f[C_SV, j] != 0.0:
            cell_f[C_SV, j] = 0.0  # beside a gas border cell no longer
            cell_f[C_SU, j] = 0.0
            cell_f[C_SP, j] = 0.0
    elif (j == 0 and not left_open) or (j == n - 1 and not right_open) or (
            vac_left and vac_right):
        cell_f[C_SV, j] = 0.0
        cell_f[C_SU, j] = 0.0
        cell_f[C_SP, j] = 0.0
    else:
        back = max(j - 1, 0)  # a missing neighbour's difference is replaced below
        ahead = min(j + 1, n - 1)
        raw_u = node_f[N_AVG_U_MINUS, j + 1] - node_f[N_AVG_U_PLUS, j]
        raw_p = node_f[N_AVG_P, j + 1] - node_f[N_AVG_P, j]
        back_u = cell_f[C_U, j] - cell_f[C_U, back]
        forward_u = cell_f[C_U, ahead] - cell_f[C_U, j]
        back_p = cell_f[C_P, j] - cell_f[C_P, back]
        forward_p = cell_f[C_P, ahead] - cell_f[C_P, j]
        back_v = cell_f[C_V, j] - cell_f[C_V, back]
        forward_v = cell_f[C_V, ahead] - cell_f[C_V, j]
        hg = 0.0 if plain else cell_f[C_HG, j]
        if hg != 0.0:  # limit the departure from hydrostatic equilibrium
            raw_p -= 2.0 * hg
            back_p -= hg + cell_f[C_HG, back]
            forward_p -= hg + cell_f[C_HG, ahead]
        if vac_left:
            back_u, back_p, back_v = forward_u, forward_p, forward_v
        elif vac_right:
            forward_u, forward_p, forward_v = back_u, back_p, back_v
        if limiter == LIMITER_ADAPTIVE and phase == GAS:
            bound_u, bound = adaptive_bounds(raw_u)
            raw_v = node_f[N_AVG_V_MINUS, j + 1] - node_f[N_AVG_V_PLUS, j]
            du = bounded_van_leer(raw_u, back_u, forward_u, bound_u)
            dp = bounded_van_leer(raw_p, back_p, forward_p, bound)
            dv = bounded_van_leer(raw_v, back_v, forward_v, bound)
        else:
            du = _van_leer(raw_u, back_u, forward_u)
            dp = _van_leer(raw_p, back_p, forward_p)
            dv = 0.0
            if phase == GAS:
                raw_v = node_f[N_AVG_V_MINUS, j + 1] - node_f[N_AVG_V_PLUS, j]
                dv = _van_leer(raw_v, back_v, forward_v)
        V = cell_f[C_V, j]
        P = cell_f[C_P, j]
        # (5.9) bounds du by V (1 - V/V_v) dm/dt >= 0 while P >= p_v (V <= V_v on
        # the cell's curve): a non-positive du needs no V_v
        if du > 0.0 or P < params[row, P_V]:
            v_v = math.inf  # a gas's (threshold_volume), without the call
            if phase == SOLID and (plain or not is_mie_gruneisen(params, row)):
                curve = curve_of_state(params, row, V, P)  # the faces' curve too
                v_v = curve_threshold_volume(V, curve, params[row, P_V] - P)
            elif phase != GAS:
                v_v = threshold_volume(params, row, V, P, cell_f[C_TAU, j])
            # V (1 - V/V_v) is V itself for V_v = inf and a finite V (V/inf = 0)
            room = V if v_v == math.inf and math.isfinite(V) else V * (1.0 - V / v_v)
            du = min(du, room * cell_mass(cell_f, node_f, j, geometry) / dt)
        cell_f[C_SV, j] = dv
        cell_f[C_SU, j] = du
        cell_f[C_SP, j] = dp
    cell_faces_of(params, cell_f, faces, j, plain, curve, row, phase)


@njit(**INLINE)
def grid_materials(params):
    """(any solid material, any Mie-Grueneisen one) in the material table ``params``."""
    solids = False
    mg = False
    for row in range(params.shape[0]):
        solids = solids or int(params[row, PHASE]) == SOLID
        mg = mg or is_mie_gruneisen(params, row)
    return solids, mg


@njit(**INLINE)
def is_plain_grid(params, bc_kind):
    """True for a grid without gravity (``bc_kind[BK_GRAVITY]`` 0: every C_HG is 0) and
    without a Mie-Grueneisen material: what :func:`cell_faces` and :func:`new_cell_slopes`
    need of such cells then folds out of their loop (docs/kernels.md, "Planar loops")."""
    return bc_kind[BK_GRAVITY] == 0 and not grid_materials(params)[1]


def _new_slopes(params, cell_f, cell_i, node_i, node_f, dt, order, faces, geometry, bc_kind):
    """Slopes (5.2c) from the time-averaged node values, limited by (5.8) (or the
    bounds of ``bc_kind[BK_LIMITER]``, :mod:`emuscl.scheme.limiter`) and (5.9)
    (order 2; order 1 keeps them zero except beside a gas border cell,
    :func:`emuscl.scheme.gasborder.beside_gas_border_cell`), then the next step's face states of every cell
    (:func:`cell_faces`); cell j also moves node j (5.7), the last cell node n too.

    A cell next to a domain end has zero slopes, except next to a pressure boundary
    (docs/theory.md, "Pressure boundaries"). A cell next to an open vacuum or a pressure
    boundary has no neighbour on that side: van Leer's limiter (5.8) then uses the difference to its
    other neighbour for both sides (a one-sided limiter), and zero if it has none.

    The planar loops are copies of their own (:func:`new_cell_slopes` inlined with the
    constant ``GEOMETRY_PLANAR``), two of them for a grid without gravity and
    Mie-Grueneisen cells (:func:`is_plain_grid`), one of these with the paper's limiter
    as a constant: docs/kernels.md, "Planar loops"."""
    n = cell_f.shape[1]
    left_open = bc_kind[BK_LEFT] == BC_PRESSURE
    right_open = bc_kind[BK_RIGHT] == BC_PRESSURE
    limiter = bc_kind[BK_LIMITER]
    plain = is_plain_grid(params, bc_kind)
    if geometry == GEOMETRY_PLANAR and plain and limiter == LIMITER_PAPER:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            new_cell_slopes(params, cell_f, cell_i, node_i, node_f, dt, order, faces, j, n,
                            left_open, right_open, GEOMETRY_PLANAR, LIMITER_PAPER, True)
    elif geometry == GEOMETRY_PLANAR and plain:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            new_cell_slopes(params, cell_f, cell_i, node_i, node_f, dt, order, faces, j, n,
                            left_open, right_open, GEOMETRY_PLANAR, limiter, True)
    elif geometry == GEOMETRY_PLANAR:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            new_cell_slopes(params, cell_f, cell_i, node_i, node_f, dt, order, faces, j, n,
                            left_open, right_open, GEOMETRY_PLANAR, limiter, False)
    else:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            new_cell_slopes(params, cell_f, cell_i, node_i, node_f, dt, order, faces, j, n,
                            left_open, right_open, geometry, limiter, False)


new_slopes, new_slopes_parallel = loop_kernels(_new_slopes)


@njit(**JIT)
def advance(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right, faces,
            t, dt_max, cfl, step_rule, order, eps, events, diag, threads):
    """One step from t. Returns (status, dt, number of events).

    ``threads`` None steps on one thread; an int (the count set by
    ``numba.set_num_threads``) uses the parallel loops. The kernels are chosen by the
    argument's type (:func:`emuscl.jit.pick_loop`), so only those used are compiled."""
    pick_loop(threads, reconstruct_faces, reconstruct_faces_parallel)(
        params, cell_f, cell_i, faces)
    return advance_from_faces(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left,
                              bc_right, faces, t, dt_max, cfl, step_rule, order, eps, events, diag,
                              threads)


@njit(**JIT)
def advance_from_faces(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right,
                       faces, t, dt_max, cfl, step_rule, order, eps, events, diag, threads):
    """:func:`advance` with the face states of the step's start already in ``faces``; a
    step that succeeds leaves the next step's there (the last pass builds them), so a
    run of steps reconstructs only once (:func:`emuscl.scheme.run.advance_many`)."""
    gas_border_faces(params, cell_f, cell_i, node_f, node_i, faces, bc_kind)
    solve_nodes = pick_loop(threads, solve_interior_nodes, solve_interior_nodes_parallel)
    status, n_events, dt_nodes = solve_nodes(
        params, cell_f, cell_i, node_f, node_i, faces, order, eps, cfl, step_rule, dt_max, events,
        diag, bc_kind[BK_GEOMETRY])
    if status != STEP_OK:
        return status, 0.0, n_events
    return finish_step(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right,
                       faces, t, cfl, step_rule, order, eps, events, diag, threads, n_events,
                       dt_nodes)


@njit(**JIT)
def finish_step(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right, faces,
                t, cfl, step_rule, order, eps, events, diag, threads, n_events, dt_nodes):
    """The rest of a step after the interior node solves (``n_events`` vacuum events so
    far, ``dt_nodes`` their bound (5.10)): the two end nodes, the time step, damage, the
    update, the slopes and next faces. Returns (status, dt, number of events).

    A kernel of its own, so that a cold run can compile it on a second core while it
    compiles the node solver (:mod:`emuscl.scheme.warmup`)."""
    geometry = bc_kind[BK_GEOMETRY]
    status, n_events = solve_boundary(params, cell_f, cell_i, node_f, node_i, faces,
                                      bc_kind[BK_LEFT], bc_left, t, eps, MATERIAL_RIGHT, order,
                                      events, n_events, geometry)
    if status != STEP_OK:
        diag[D_INDEX] = 0
        diag[D_WHAT] = FAILED_NODE
        return status, 0.0, n_events
    status, n_events = solve_boundary(params, cell_f, cell_i, node_f, node_i, faces,
                                      bc_kind[BK_RIGHT], bc_right, t, eps, MATERIAL_LEFT, order,
                                      events, n_events, geometry)
    if status != STEP_OK:
        diag[D_INDEX] = node_f.shape[1] - 1
        diag[D_WHAT] = FAILED_NODE
        return status, 0.0, n_events
    dt = choose_time_step(params, cell_f, cell_i, node_f, node_i, cfl, step_rule, dt_nodes, eps,
                          threads, geometry, bc_kind[BK_GRAVITY])
    if not dt > 0.0:
        return STEP_DT_COLLAPSED, dt, n_events
    pick_loop(threads, accumulate_damage, accumulate_damage_parallel)(
        params, cell_f, cell_i, node_f, node_i, dt)
    status = pick_loop(threads, update_cells, update_cells_parallel)(
        params, cell_f, cell_i, node_f, dt, diag, geometry, bc_kind[BK_GRAVITY])
    if status != STEP_OK:
        return status, dt, n_events
    pick_loop(threads, new_slopes, new_slopes_parallel)(
        params, cell_f, cell_i, node_i, node_f, dt, order, faces, geometry, bc_kind)
    return STEP_OK, dt, n_events
