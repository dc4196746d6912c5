"""Where the L1 error of a Riemann problem sits: the region studies of Toro's tests 2
and 5, whose order-2 L1(ρ) orders fall on the finest meshes.

* ``near_vacuum`` (Toro 2, the 123 problem): the cells whose exact density is below
  :data:`NEAR_VACUUM_FRACTION` of the lower initial density, the tail of the two fans and
  the centre plateau (3.3 % of the mass). In the mass coordinate the fan's tail is
  nearly singular (rho ~ |mu|^(5/6), u - u* ~ |mu|^(1/6) down to the plateau of mass
  +-0.00114 kg/m², 1.8 cells at N = 800); the first cell on each side of the centre,
  which spans the steepest part of the fan, is heated all through the run (e = E - u²/2
  of a cell across a fan gains the fan's velocity variance, as at a gas border facing a
  vacuum); the problem is self-similar, so N and t enter as N t only and the heating
  grows with N (entropy 2.9 times the exact one at 100 cells, 3.9 at 800); and the L1
  norm over x, sum |Δρ| V dm = sum |Δρ/ρ| dm, weights these 50x stretched cells by their
  relative error. Their error does not fall from 200 to 1600 cells, at either order;
  outside them the order-2 error falls at order 1 at every refinement.
* ``shocks`` (Toro 5): the cells within :data:`JUMP_WINDOW` cells of an exact jump are
  left out; what remains at order 2 is the density noise the strong right shock leaves
  behind it, of a mesh-independent relative size (about 0.4 %, zero mean), stationary in
  the mass coordinate like every entropy wave. The first-order scheme damps it.

:func:`region_study` adds the checks, a table and a figure to the case's section.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .checks import Figure, Section, check, format_value, markdown_table
from .norms import observed_orders

#: The near-vacuum region of Toro 2: exact density below this fraction of the lower
#: initial density.
NEAR_VACUUM_FRACTION = 0.2
#: Cells left out on each side of every exact jump of Toro 5.
JUMP_WINDOW = 4
#: A jump of the sampled exact density: a change above this fraction of its range.
JUMP_FRACTION = 0.05
#: The middle part of a plateau over which its noise is measured (fraction left out at
#: each end).
PLATEAU_MARGIN = 0.2
#: Cells from the centre whose relative density error the Toro 2 figure shows.
CENTRE_CELLS = 12
#: Lowest entropy ratio of Toro 2's centre cell expected at every N.
CENTRE_HEATING = 1.5
#: Lowest order-2 observed order of L1(ρ) expected outside the near-vacuum region.
OUTSIDE_ORDER = 0.9
#: Lowest order-1 observed order of L1(ρ) expected outside the jump windows.
SHOCK_FREE_ORDER_1 = 0.8
#: Bounds of the order-2 plateau noise's finest/coarsest ratio for "mesh-independent".
NOISE_RATIO = (0.5, 2.0)


def _cell_errors(run: dict, name: str = "rho") -> np.ndarray:
    """|q_j - q(mu_j)| dx_j of a :func:`emuscl.verify.norms.riemann_errors` result."""
    return np.abs(run["final"][name] - run["reference"][name]) * run["dx"]


def near_vacuum_mask(run: dict, density_floor: float) -> np.ndarray:
    """Cells whose exact density lies below ``density_floor``."""
    return run["reference"]["rho"] < density_floor


def jump_cells(run: dict) -> np.ndarray:
    """Indices j with an exact jump between cells j and j + 1."""
    rho = run["reference"]["rho"]
    spread = float(np.nanmax(rho) - np.nanmin(rho))
    return np.nonzero(np.abs(np.diff(rho)) > JUMP_FRACTION * spread)[0]


def outside_jumps_mask(run: dict, window: int = JUMP_WINDOW) -> np.ndarray:
    """Cells farther than ``window`` cells from every exact jump."""
    mask = np.ones(run["final"]["rho"].size, dtype=bool)
    for j in jump_cells(run):
        mask[max(0, j - window + 1):j + window + 1] = False
    return mask


def right_plateau(run: dict) -> slice:
    """The middle of the plateau between the contact (the centre node) and the
    rightmost jump: :data:`PLATEAU_MARGIN` of it left out at each end."""
    centre = run["final"]["rho"].size // 2
    last = int(jump_cells(run)[-1])
    width = last - centre
    return slice(centre + int(PLATEAU_MARGIN * width), last + 1 - int(PLATEAU_MARGIN * width))


def plateau_noise(run: dict) -> float:
    """rms of rho/rho_exact - 1 over :func:`right_plateau`."""
    s = right_plateau(run)
    rel = run["final"]["rho"][s] / run["reference"]["rho"][s] - 1.0
    return float(np.sqrt(np.mean(rel * rel)))


def entropy_ratio(run: dict, gamma: float, cell: int) -> float:
    """(p/rho^gamma) / (p/rho^gamma)_exact of ``cell``: above 1 when it is too hot."""
    f, r = run["final"], run["reference"]
    return float((f["p"][cell] / f["rho"][cell] ** gamma)
                 / (r["p"][cell] / r["rho"][cell] ** gamma))


def _orders_text(orders) -> str:
    return ", ".join(f"{o:.2f}" for o in orders)


def region_study(sec: Section, runs: dict, refines, directory: Path | None,
                 figures: bool = True) -> None:
    """Add the region study of ``sec.data['case'].regions`` to the section (see the
    module docstring); ``runs[order, refine]`` are the study's runs."""
    kind = sec.data["case"].regions
    ns = sec.data["ns"]
    if kind == "near_vacuum":
        _near_vacuum(sec, runs, refines, ns, directory, figures)
    elif kind == "shocks":
        _shocks(sec, runs, refines, ns, directory, figures)


def _near_vacuum(sec, runs, refines, ns, directory, figures):
    problem = sec.data["problem"]
    name = f"Riemann {sec.data['case'].label}"
    floor = NEAR_VACUUM_FRACTION * min(layer.state.rho for layer in problem.layers)
    gamma = float(problem.material_of(0).gamma)
    errs = {}
    for o in (1, 2):
        inside, outside = [], []
        for k in refines:
            run = runs[o, k]
            e = _cell_errors(run)
            mask = near_vacuum_mask(run, floor)
            inside.append(float(e[mask].sum()))
            outside.append(float(e[~mask].sum()))
        errs[o] = (inside, outside)
    out_orders = observed_orders(ns, errs[2][1])
    sec.add(check(name, f"order 2: L1(ρ) outside the near-vacuum (exact ρ ≥ "
                        f"{format_value(floor)} kg/m³) converges", min(out_orders), ">=",
                  OUTSIDE_ORDER, expectation=f"observed order ≥ {OUTSIDE_ORDER} between "
                  "successive N", measured=_orders_text(out_orders)))
    centre = [entropy_ratio(runs[2, k], gamma, runs[2, k]["final"]["rho"].size // 2)
              for k in refines]
    sec.add(check(name, "order 2: the first cell right of the centre is heated at every N",
                  min(centre), ">=", CENTRE_HEATING,
                  expectation=f"(p/ρ^γ)/(p/ρ^γ)_exact ≥ {CENTRE_HEATING:g} at every N (the "
                  "heating does not fall with N)", measured=_orders_text(centre)))
    finest = runs[2, refines[-1]]
    mass_share = float(np.sum(finest["dm"][near_vacuum_mask(finest, floor)])
                       / np.sum(finest["dm"]))
    rows = []
    for i, n in enumerate(ns):
        total = errs[2][0][i] + errs[2][1][i]
        rows.append([n, format_value(errs[1][1][i]), format_value(errs[2][1][i]),
                     format_value(errs[1][0][i]), format_value(errs[2][0][i]),
                     f"{100 * errs[2][0][i] / total:.0f} %", format_value(centre[i])])
    lines = sec.body
    lines += ["", f"**Where the error sits.** The near-vacuum cells (exact ρ < "
              f"{format_value(floor)} kg/m³: the tails of the two fans and the centre "
              f"plateau, {100 * mass_share:.1f} % of the mass) against the rest, L1(ρ) in "
              "kg/m²:", ""]
    lines += markdown_table(["N", "outside o1", "outside o2", "near-vacuum o1",
                             "near-vacuum o2", "near-vacuum share o2",
                             "entropy ratio, centre cell o2"], rows)
    lines += ["", "Outside the near-vacuum the order-2 error falls at order "
              f"{_orders_text(out_orders)} (order 1: {_orders_text(observed_orders(ns, errs[1][1]))}); "
              "inside it neither order converges over these meshes, and it is where the "
              "total order drops. Not a defect of the code: in the mass coordinate the fan's "
              "tail is nearly singular (ρ ∝ |μ|^(5/6), u − u* ∝ |μ|^(1/6) down to the centre "
              "plateau, which holds 0.0023 kg/m², 1.8 cells at N = 800), so the cells there "
              "keep relative errors of tens of per cent that grow as the mesh resolves ever "
              "lower densities. The first cell on each side of the centre, which spans the "
              "steepest part of the fan, is heated all through the run (e = E − u²/2 of a "
              "cell across a fan gains the fan's velocity variance, the mechanism of a gas "
              "border facing a vacuum; here no vacuum opens): its entropy p/ρ^γ climbs to "
              "the ratio in the table, and since the problem is self-similar N and t enter "
              "only as N t, so the heating grows with N. The L1 norm over x, "
              "Σ |Δρ| V dm = Σ |Δρ/ρ| dm, weights these cells, 50 times wider than the "
              "initial ones, by their relative error. The asymptotic order 1 needs cells "
              "much smaller than the plateau."]
    if figures and directory is not None:
        from ..plot.verification import error_regions_figure

        conv = {"order 1, outside": (ns, errs[1][1], 1, "-"),
                "order 2, outside": (ns, errs[2][1], 2, "-"),
                "order 1, near-vacuum": (ns, errs[1][0], 1, ":"),
                "order 2, near-vacuum": (ns, errs[2][0], 2, ":")}
        prof = {}
        for k in refines:
            run = runs[2, k]
            c = run["final"]["rho"].size // 2
            cells = np.arange(CENTRE_CELLS)
            prof[f"N = {run['n_cells']}"] = (cells, run["final"]["rho"][c + cells]
                                             / run["reference"]["rho"][c + cells] - 1.0)
        file = error_regions_figure(conv, prof, directory, f"{sec.key}_regions.png",
                                    f"{problem.title}: where the L1(ρ) error sits",
                                    "cell index from the centre (right side)",
                                    "ρ/ρ_exact − 1 (order 2)")
        sec.figures.append(Figure(file, f"{sec.data['case'].label}: left, L1(ρ) outside and "
                                  "inside the near-vacuum region against N; right, the "
                                  "relative density error of the cells right of the centre "
                                  "at each N (order 2)."))


def _shocks(sec, runs, refines, ns, directory, figures):
    problem = sec.data["problem"]
    name = f"Riemann {sec.data['case'].label}"
    outside = {o: [float(_cell_errors(runs[o, k])[outside_jumps_mask(runs[o, k])].sum())
                   for k in refines] for o in (1, 2)}
    noise = {o: [plateau_noise(runs[o, k]) for k in refines] for o in (1, 2)}
    first_orders = observed_orders(ns, outside[1])
    sec.add(check(name, f"order 1: L1(ρ) farther than {JUMP_WINDOW} cells from every jump "
                        "converges", min(first_orders), ">=", SHOCK_FREE_ORDER_1,
                  expectation=f"observed order ≥ {SHOCK_FREE_ORDER_1} between successive N",
                  measured=_orders_text(first_orders)))
    ratio = noise[2][-1] / noise[2][0]
    sec.add(check(name, "order 2: the density noise behind the right shock is "
                        "mesh-independent", ratio, "between", NOISE_RATIO,
                  expectation="rms(ρ/ρ_exact − 1) over the plateau's middle: finest / "
                  f"coarsest N in [{NOISE_RATIO[0]:g}, {NOISE_RATIO[1]:g}]",
                  measured=", ".join(f"{100 * v:.2f} %" for v in noise[2])))
    rows = [[n, format_value(outside[1][i]), format_value(outside[2][i]),
             f"{100 * noise[1][i]:.3f} %", f"{100 * noise[2][i]:.3f} %"]
            for i, n in enumerate(ns)]
    lines = sec.body
    lines += ["", f"**Where the error sits.** L1(ρ) in kg/m² of the cells farther than "
              f"{JUMP_WINDOW} cells from every exact jump, and the rms relative density "
              "deviation over the middle 60 % of the plateau between the contact and the "
              "right shock:", ""]
    lines += markdown_table(["N", "outside o1", "outside o2", "plateau noise o1",
                             "plateau noise o2"], rows)
    lines += ["", "Away from the jumps the first-order error falls at order "
              f"{_orders_text(first_orders)}; the second-order error does not fall "
              f"({_orders_text(observed_orders(ns, outside[2]))}): the strong right shock "
              "(pressure ratio 37) leaves a density noise of a mesh-independent relative "
              "size behind it, with zero mean (mass is conserved), and as an entropy wave "
              "it stays where it was made in the mass coordinate. The jumps' own cells "
              "contribute an error of the order of the jump times a cell that depends on "
              "where each shock sits inside its cell at t_end, so the total order "
              "scatters between refinements. A minmod limiter in place of (5.8) (tried, "
              "not kept) lowers the noise to about 0.15 % but leaves it mesh-independent: "
              "it is the post-shock noise of a second-order Godunov scheme at a strong "
              "shock, not a coding error."]
    if figures and directory is not None:
        from ..plot.verification import error_regions_figure

        conv = {"order 1, outside the jumps": (ns, outside[1], 1, "-"),
                "order 2, outside the jumps": (ns, outside[2], 2, "-")}
        prof = {}
        for o, k in ((2, refines[0]), (2, refines[-1]), (1, refines[-1])):
            run = runs[o, k]
            s = right_plateau(run)
            rel = run["final"]["rho"][s] / run["reference"]["rho"][s] - 1.0
            prof[f"order {o}, N = {run['n_cells']}"] = (np.linspace(PLATEAU_MARGIN,
                                                                    1 - PLATEAU_MARGIN,
                                                                    rel.size), rel)
        file = error_regions_figure(conv, prof, directory, f"{sec.key}_regions.png",
                                    f"{problem.title}: where the L1(ρ) error sits",
                                    "position across the plateau (contact 0, shock 1)",
                                    "ρ/ρ_exact − 1")
        sec.figures.append(Figure(file, f"{sec.data['case'].label}: left, L1(ρ) away from "
                                  "the jumps against N; right, the relative density "
                                  "deviation across the plateau between contact and right "
                                  "shock."))


__all__ = ["JUMP_WINDOW", "NEAR_VACUUM_FRACTION", "entropy_ratio", "jump_cells",
           "near_vacuum_mask", "outside_jumps_mask", "plateau_noise", "region_study",
           "right_plateau"]

