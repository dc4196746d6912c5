"""The side summary's slots and the wave pattern codes, shared by the wave curves of every
material (:mod:`emuscl.riemann.wavecurves`, :mod:`emuscl.riemann.mg_curves`).

A side of a node problem is summarised once (``side_state``) into a flat float tuple; its
slots are named here. The first fourteen serve the paper's materials (Section 3); the
Mie-Grueneisen (MGR) side reuses those that mean the same (state, sound speed, shear
modulus, the yield points 1 and 2, the precursor speed, P_3) and adds its energy, shear,
point 1's energy and u-jump, and the material constants. The paper's sides leave the
added slots at zero.
"""

from __future__ import annotations

# Wave pattern codes of one side.
NO_WAVE = 0
RAREFACTION = 1  # fluid rarefaction (also a hydrodynamic MGR solid, G = 0)
SHOCK = 2  # fluid shock (also a hydrodynamic MGR solid)
ELASTIC_RAREFACTION = 3
ELASTIC_PLASTIC_RAREFACTION = 4
ELASTIC_SHOCK = 5
ELASTIC_PLASTIC_SHOCKS = 6  # elastic precursor + plastic shock
ELASTOPLASTIC_SHOCK = 7  # single steady shock above P_3

# A yield point 2 closer than this (in delta = ln(V_s/V)) to the side's state: the side
# is on its compression yield line and has no elastic precursor.
ZERO_PRECURSOR = 1e-12

# The S_PHASE slot of an MGR side: not a phase code (the material is a SOLID), so that
# the paper's solid branches never see it.
MG_SIDE = 4

# Side tuple fields: phase, V_s, P_s, C_s, a_s (Murnaghan tangent modulus), beta, G,
# delta_1, delta_2, P_1, P_2, W_e(P_2), P_3, gamma (gas); MGR only: e_s, tau_s, e_1, the
# u-jump of the elastic fan from s to 1, rho0, c0, s1, s2, s3, Gamma0, a, mu_max, Y;
# solid and water only (constants of the side's curve that every evaluation would
# otherwise recompute): P_1 - P_s, P_2 - P_s (as curve_dp gives them), -V_2 = -V_s e^-d2,
# and the precursor's u-jump sqrt((P_2 - P_s)(V_s - V_2)).
(S_PHASE, S_V, S_P, S_C, S_A, S_BETA, S_G, S_D1, S_D2, S_P1, S_P2, S_W2, S_P3, S_GAMMA,
 S_E, S_TAU, S_E1, S_F1, S_RHO0, S_C0, S_S1, S_S2, S_S3, S_GAMMA0, S_MGA, S_MU_MAX,
 S_Y, S_DP1, S_DP2, S_NV2, S_F2) = range(31)
N_SIDE = 31
#: Zeros for the MGR slots of the paper's sides.
NO_MG_SLOTS = (0.0,) * (S_DP1 - S_E)
#: Zeros for the solid and water slots of the other sides.
NO_CURVE_SLOTS = (0.0,) * (N_SIDE - S_DP1)
