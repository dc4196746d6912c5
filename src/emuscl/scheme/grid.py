"""The Lagrangian state: a struct of arrays over cells and nodes, and the integer codes
stored in them.

Cells are ``j = 0 .. n-1``, nodes ``i = 0 .. n`` (node ``j`` is the left end of cell
``j``). Float data live in two 2-D arrays whose rows are the quantities below, so the
kernels take few arguments (``cell_f[C_V, j]`` is the specific volume of cell ``j``).
Every material boundary is a node; a node carries two positions ``x_minus`` (the
left slab's end) and ``x_plus`` (the right slab's end), equal unless a vacuum sits there.

Internally V = 1/rho (m^3/kg), P = p (Pa), and the mass coordinate mu is in kg/m^2
(``dm`` the cell's mass per unit area); the user's r = mu/rho_ref. Lagrangian speeds
(C, W) are in kg m^-2 s^-1.

Cell float rows ``cell_f`` (kernels: :mod:`~emuscl.scheme.step`, :mod:`~emuscl.scheme.timestep`,
:mod:`~emuscl.scheme.diagnostics`; ``build_grid`` writes every row once):

=========  ========  ==========  ===========  ======================  ===========================
row        symbol    equation    unit         written by              read by
=========  ========  ==========  ===========  ======================  ===========================
C_V        V         (5.1a)      m^3/kg       update_cells            cell_faces, violation,
                                                                      update_cells, new_slopes,
                                                                      cell_output
C_U        u         (5.1b)      m/s          update_cells            same as C_V
C_E        E         (5.1c)      J/kg         update_cells            violation, update_cells,
                                                                      cell_output
C_P        P         (5.4)-(5.6) Pa           update_cells            cell_faces, new_slopes,
                                                                      accumulate_damage,
                                                                      cell_output
C_TAU      tau       (2.3),(5.4) Pa           update_cells (solids;   update_cells, cell_faces,
                                                0 for fluids)           new_slopes, cell_output
C_DM       dm        (5.1)       kg/m^2       build_grid only         every kernel
C_SV       dV        (5.2c)      m^3/kg       new_slopes, cell_faces  cell_faces
C_SU       du        (5.2c)      m/s          new_slopes, cell_faces  cell_faces, node solves
                                                                      (du/dr = du/dm for (4.4))
C_SP       dP        (5.2c)      Pa           new_slopes, cell_faces  cell_faces, node solves
                                                                      (the slope of P - P_h)
C_HG       g dm/2    theory.md   Pa           build_grid only         cell_faces, new_slopes,
                     "Gravity"                                        update_cells, violation,
                                                                      total_energy
C_TAU_TZ   tau_tz    theory.md   Pa           update_cells            update_cells, hoop
                     "Solids in                  (cylindrical solids)    pressure, cell_output
                     cylindrical
                     ..."
=========  ========  ==========  ===========  ======================  ===========================

C_TAU_TZ is the shear of the hoop-axial plane (P_zz - P_tt)/2 of a solid in a cylinder
(plane strain): with tau it makes the full deviator (:mod:`emuscl.deviator`). It is 0 in
planar and spherical runs, where the deviator is uniaxial, and for fluids.

E is the total specific energy e + u^2/2 (for the paper's solid and water only u^2/2
matters: their pressure follows from V and tau; a Mie-Grueneisen solid's stress follows
from V, e = E - u^2/2 and tau, :func:`emuscl.eos.mie_gruneisen_update`). The slopes are
differences across the cell (face value = average +- slope/2, (5.2a,b)); ``cell_faces``
zeroes them where the faces would leave the EOS. With gravity (``[run] gravity`` g), the
hydrostatic half-increment C_HG = g dm/2 is added to them: the faces' pressures are
P -+ (dP/2 + g dm/2), so dP is the slope of the departure from hydrostatic equilibrium
(0 everywhere in it; C_HG is 0 without gravity, docs/theory.md "Gravity").

Cell int rows ``cell_i`` (written by ``build_grid`` only): ``CI_ROW`` the material row
of ``params`` (every kernel), ``CI_LAYER`` the deck layer index (the SCS split of
``step_diagnostics``).

Node float rows ``node_f``. A suffix MINUS (M) is the left slab's end (x_minus), PLUS
(P) the right slab's; P*, (dP/dt)* and <P> are one value for both ends (P* at a closed
node, 0 on both borders of a vacuum). The star rows are written by the node solves
(``solve_interior_nodes`` for nodes 1..n-1, ``solve_boundary`` for nodes 0 and n); the
averages by ``average_node`` during ``choose_time_step``, so after it they belong to the
step it returned:

==============  ==========  ============  ============  ==================  =====================
row             symbol      equation      unit          written by          read by
==============  ==========  ============  ============  ==================  =====================
N_XM, N_XP      x-, x+      (5.7)         m             new_slopes,         closing_time,
                                                        solve_boundary      node solves (gap),
                                                        (on closing)        step_diagnostics,
                                                                            probe_values,
                                                                            cell_output,
                                                                            first_tangled_node
N_DAMAGE        D           (5.3b)        s             accumulate_damage   accumulate_damage
N_PGUESS        P_guess     (3.18)        Pa            average_node        solve_interior_nodes
N_PV            p_v         (2.11)        Pa            solve_interior_     step_diagnostics
                                                        nodes
N_USM, N_USP    u*-, u*+    (3.14)-(3.19) m/s           node solves         average_node,
                                                                            closing_time,
                                                                            violation
N_PS            P*          (3.14)-(3.19) Pa            node solves         average_node,
                                                                            violation,
                                                                            step_diagnostics
N_UTM, N_UTP    (du/dt)*    (4.4)-(4.7)   m/s^2         node solves         same as N_USM
N_PT            (dP/dt)*    (4.4)-(4.6)   Pa/s          node solves         same as N_PS
N_CM, N_CP      C*          (4.4)         kg m^-2 s^-1  node solves         average_node
N_VM, N_VP      V*          (3.14)-(3.19) m^3/kg        node solves         average_node
N_WM, N_WP      W           (5.10)        kg m^-2 s^-1  solve_boundary      choose_time_step
N_AVG_U_MINUS,  <u>         (5.1d)        m/s           average_node        update_cells,
N_AVG_U_PLUS                                                                new_slopes,
                                                                            probe_values
N_AVG_P         <P>         (5.1e)        Pa            average_node        same as N_AVG_U_*
N_AVG_V_MINUS,  <V>         V_t = -P_t/C*^2 m^3/kg      average_node        new_slopes (gas)
N_AVG_V_PLUS
==============  ==========  ============  ============  ==================  =====================

W (the leading wave speeds) is kept for the domain's two end nodes only: interior
nodes fold theirs into the step bound (5.10) as they are solved (``cfl_bound``).

Node int rows ``node_i``:

==========  ========================================  ==================  ==================
row         holds                                     written by          read by
==========  ========================================  ==================  ==================
NI_VAC      1 while a vacuum is open at the node      node solves         most kernels
            (3.2)
NI_CRACKED  1 once the node has cracked: phi = 0 in   interior solves,    node solves,
            (2.11); from t = 0 at an unbonded         accumulate_damage,  accumulate_damage,
            interface                                 unbond_nodes        step_diagnostics
NI_ITER     Newton iterations of the last solve       interior solves     benchmarks
NI_TB       Tuler-Butcher state ``TB_*`` (5.3b), or   accumulate_damage,  interior solves,
            an unbonded interface (TB_UNBONDED*)      interior solves,    contact_band
                                                      unbond_nodes
NI_STATUS   the solve's failure status (scratch)      interior solves     _gather_nodes
NI_EVENT    ``MARK_*``: opened/closed (scratch)       interior solves     _gather_nodes
NI_CAUSE    ``CAUSE_*`` of the node's open vacuum     interior solves     _gather_nodes
==========  ========================================  ==================  ==================

"interior solves" is ``solve_interior_nodes`` (nodes 1..n-1), "node solves" it and
``solve_boundary`` (nodes 0 and n).

The two scratch rows are zero again after every step (``_gather_nodes`` clears them).
A gap between two layers is a node with ``NI_VAC = 1`` and ``x_plus > x_minus`` from
t = 0 (``emuscl.simulation.Setup``); a closing between two solids sets ``NI_CRACKED``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

(C_V, C_U, C_E, C_P, C_TAU, C_DM, C_SV, C_SU, C_SP, C_HG, C_TAU_TZ) = range(11)
N_CELL_F = 11
CI_ROW, CI_LAYER = range(2)
N_CELL_I = 2

(N_XM, N_XP, N_DAMAGE, N_PGUESS, N_PV,
 N_USM, N_USP, N_PS, N_UTM, N_UTP, N_PT,
 N_CM, N_CP, N_VM, N_VP, N_WM, N_WP,
 N_AVG_U_MINUS, N_AVG_U_PLUS, N_AVG_P, N_AVG_V_MINUS, N_AVG_V_PLUS) = range(22)
N_NODE_F = 22
(NI_VAC, NI_CRACKED, NI_ITER, NI_TB, NI_STATUS, NI_EVENT, NI_CAUSE) = range(7)
N_NODE_I = 7

# Values of NI_TB: the node is intact; it cracked by Tuler-Butcher (5.3b) and has not
# opened since; it opened after such a crack; it is an unbonded layer interface (a deck's
# bond = "unbonded"), cracked from t = 0, that has not opened yet; such an interface that
# has opened. TB_CRACKED and TB_UNBONDED carry no tension (phi = 0 in (2.11)) and have no
# contact band until their first opening; from then on both have the band of a crack that
# has opened before, but only a crack holds the tension of its closed faces: an unbonded
# interface never carries tension.
TB_INTACT, TB_CRACKED, TB_OPENED, TB_UNBONDED, TB_UNBONDED_OPENED = range(5)
# Values of NI_EVENT during a step: nothing, a vacuum opened, a vacuum closed.
MARK_NONE, MARK_OPENED, MARK_CLOSED = range(3)
# Event kinds (the event rows' kind column): a vacuum closed, a vacuum opened.
EVENT_CLOSE, EVENT_OPEN = 0, 1
# Causes of an opening (NI_CAUSE, the event rows' cause column): the local Riemann
# problem (F(p_v) >= 0, (3.2)/(5.3a): spall or cavitation at the threshold p_v), or a
# Tuler-Butcher crack (5.3b) that set p_v to 0. Closings record CAUSE_RIEMANN.
CAUSE_RIEMANN, CAUSE_TULER_BUTCHER = 0, 1

# Scratch arrays of a run (owned by :class:`emuscl.scheme.driver.Workspace`).
# Face rows: the left face's V, u, P and the right face's V, u, P of every cell (5.2a,b),
# then the shear tau of the left and right face (a Mie-Grueneisen side's tau; the cell's
# tau for the other phases, whose node solves ignore it).
F_VL, F_UL, F_PL, F_VR, F_UR, F_PR, F_TL, F_TR = range(8)
N_FACE_ROWS = 8
# Failure slots: the failing node or cell index, and what failed (FAILED_*).
D_INDEX, D_WHAT = range(2)
N_FAILURE_SLOTS = 2
FAILED_NODE, FAILED_CELL = 0, 1
# Columns of an event row: the node, EVENT_*, CAUSE_*, the time after the step.
E_NODE, E_KIND, E_CAUSE, E_T = range(4)
N_EVENT_COLUMNS = 4

# Slots of ``Grid.bc_kind``: the left and right boundary kinds (``BC_*``), the
# geometry code (``GEOMETRY_*``), the slope limiter
# (:data:`emuscl.scheme.limiter.LIMITERS`) and 1 if any cell has gravity (C_HG != 0),
# else 0, the integers every step kernel needs besides the grid.
BK_LEFT, BK_RIGHT, BK_GEOMETRY, BK_LIMITER, BK_GRAVITY = range(5)
N_BC_KIND = 5
# Geometry codes: the area exponent n of A(x) = x^n (docs/theory.md, "Cylindrical and
# spherical symmetry"); ``[run] geometry`` names them.
GEOMETRY_PLANAR, GEOMETRY_CYLINDRICAL, GEOMETRY_SPHERICAL = 0, 1, 2
GEOMETRY_NAMES = {"planar": GEOMETRY_PLANAR, "cylindrical": GEOMETRY_CYLINDRICAL,
                  "spherical": GEOMETRY_SPHERICAL}

# Boundary kinds (``Grid.bc_kind``).
BC_VACUUM, BC_WALL, BC_TRANSMISSIVE, BC_VELOCITY, BC_PRESSURE = range(5)
BC_NAMES = {"vacuum": BC_VACUUM, "wall": BC_WALL, "transmissive": BC_TRANSMISSIVE,
            "velocity": BC_VELOCITY, "pressure": BC_PRESSURE}

# Step kernel status codes.
STEP_OK = 0
STEP_RIEMANN_FAILED = 1
STEP_NONFINITE = 2
STEP_DT_COLLAPSED = 3
STEP_TANGLED = 4


@dataclass
class Grid:
    """All arrays of a run; ``params`` is the material table of :func:`materials.pack`."""

    params: np.ndarray
    cell_f: np.ndarray
    cell_i: np.ndarray
    node_f: np.ndarray
    node_i: np.ndarray
    bc_kind: np.ndarray  # (N_BC_KIND,) int64: boundary kinds, geometry, limiter, gravity (BK_*)
    bc_left: np.ndarray  # (n, 2) table t, value (one row for a constant)
    bc_right: np.ndarray

    @property
    def n_cells(self) -> int:
        return self.cell_f.shape[1]

    @classmethod
    def empty(cls, params, n_cells: int) -> "Grid":
        node_f = np.zeros((N_NODE_F, n_cells + 1))
        node_f[N_PGUESS] = np.nan
        return cls(
            params=params,
            cell_f=np.zeros((N_CELL_F, n_cells)),
            cell_i=np.zeros((N_CELL_I, n_cells), dtype=np.int64),
            node_f=node_f,
            node_i=np.zeros((N_NODE_I, n_cells + 1), dtype=np.int64),
            bc_kind=np.array([BC_TRANSMISSIVE, BC_TRANSMISSIVE, GEOMETRY_PLANAR, 0, 0],
                             dtype=np.int64),
            bc_left=np.zeros((1, 2)),
            bc_right=np.zeros((1, 2)),
        )

    def copy(self) -> "Grid":
        return Grid(*(np.array(a, copy=True) for a in (
            self.params, self.cell_f, self.cell_i, self.node_f, self.node_i,
            self.bc_kind, self.bc_left, self.bc_right)))


def build_grid(params, rows, layers, dm, V, u, E_or_none, P, x_left, bc_kind, bc_left, bc_right,
               tau=None, gravity=0.0, geometry=GEOMETRY_PLANAR, limiter=0) -> Grid:
    """A grid from per-cell arrays (rows: material rows; layers: deck layer index).

    ``P`` is the cell pressure for solid and water; for gas cells ``E_or_none`` holds
    the conserved energy averages (P then follows from V, u, E by (5.6)) or, where it
    is nan, E is formed from P. ``tau`` (optional, per cell) is the shear of the
    Mie-Grueneisen cells (0 where not given or nan): their E = e + u^2/2 with e from
    the EOS at (V, P, tau) (:func:`emuscl.mie_gruneisen.state_energy`). The paper's
    solid derives its tau from (V, P). ``gravity`` (m/s^2 along x) sets C_HG = g dm/2.
    ``geometry`` (``GEOMETRY_*``): off planar x is the radius and the nodes follow from
    the cell volumes, x_(j+1)^(n+1) = x_j^(n+1) + (n+1) V_j dm_j. ``limiter``: the
    slope limiter's code (:data:`emuscl.scheme.limiter.LIMITERS`, 0 the paper's)."""
    from ..eos import clipped_tau, gas_energy, gas_pressure
    from ..materials import GAS, PHASE, SOLID
    from ..mie_gruneisen import is_mie_gruneisen, state_energy

    n = len(dm)
    grid = Grid.empty(params, n)
    grid.cell_i[CI_ROW] = rows
    grid.cell_i[CI_LAYER] = layers
    grid.cell_f[C_DM] = dm
    grid.cell_f[C_HG] = 0.5 * float(gravity) * np.asarray(dm, dtype=float)
    grid.cell_f[C_V] = V
    grid.cell_f[C_U] = u
    grid.cell_f[C_P] = P
    E = np.full(n, np.nan) if E_or_none is None else np.asarray(E_or_none, dtype=float)
    for j in range(n):
        row = int(rows[j])
        phase = int(params[row, PHASE])
        if phase == GAS:
            if np.isnan(E[j]):
                E[j] = gas_energy(params, row, V[j], u[j], P[j])
            grid.cell_f[C_P, j] = gas_pressure(params, row, V[j], u[j], E[j])
        elif is_mie_gruneisen(params, row):
            shear = 0.0 if tau is None or np.isnan(tau[j]) else float(tau[j])
            grid.cell_f[C_TAU, j] = shear
            grid.cell_f[C_E, j] = state_energy(params, row, V[j], P[j], shear) + 0.5 * u[j] ** 2
            continue
        elif phase == SOLID:
            grid.cell_f[C_TAU, j] = clipped_tau(params, row, V[j], P[j])
        grid.cell_f[C_E, j] = E[j] if phase == GAS else 0.5 * u[j] ** 2
    volumes = np.concatenate([[0.0], np.cumsum(np.asarray(V) * np.asarray(dm))])
    if geometry == GEOMETRY_PLANAR:
        x = x_left + volumes
    else:
        k = geometry + 1.0
        x = (x_left ** k + k * volumes) ** (1.0 / k)
        x[0] = x_left
    grid.node_f[N_XM] = x
    grid.node_f[N_XP] = x
    grid.bc_kind[BK_LEFT] = bc_kind[0]
    grid.bc_kind[BK_RIGHT] = bc_kind[1]
    grid.bc_kind[BK_GEOMETRY] = geometry
    grid.bc_kind[BK_LIMITER] = limiter
    grid.bc_kind[BK_GRAVITY] = int(np.any(grid.cell_f[C_HG] != 0.0))
    grid.bc_left = np.ascontiguousarray(bc_left, dtype=float).reshape(-1, 2)
    grid.bc_right = np.ascontiguousarray(bc_right, dtype=float).reshape(-1, 2)
    return grid


def unbond_nodes(grid: Grid, nodes) -> None:
    """Mark the layer-interface ``nodes`` unbonded (a deck's ``bond = "unbonded"``): cracked
    from t = 0 (phi = 0 in (2.11): threshold 0, no tension) in state ``TB_UNBONDED``, so
    the interface opens as soon as its Riemann problem separates the two faces and, once
    it has opened (``TB_UNBONDED_OPENED``), closes and reopens within the contact band of
    a crack that has opened before (:func:`emuscl.scheme.fracture.contact_band`), without
    the tension such a crack's closed faces hold."""
    for i in nodes:
        grid.node_i[NI_CRACKED, i] = 1
        grid.node_i[NI_TB, i] = TB_UNBONDED
