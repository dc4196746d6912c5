"""Convergence studies: every Riemann problem of the case table at several meshes and both
orders, and the order of accuracy on smooth simple waves.

Order 1 is the first-order Godunov scheme (all slopes zero, the paper's Fig. 5), order 2
the E-MUSCL scheme.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .cases import RiemannCase, case_title, load_quietly
from .checks import Figure, Section, check, format_value, markdown_table
from .norms import observed_orders, riemann_errors, smooth_errors
from .regions import region_study

#: Largest error of a computed vacuum border at the finest N, as a fraction of the exact
#: gap (compared in metres: a tolerance in cell widths grows with a stretched border cell).
VACUUM_BORDER_TOLERANCE = 0.05

#: Refinement of the paper problems' extra order-2 figure (the paper's Fig. 6: 3x the cells).
PAPER_FINE_REFINE = 3


def riemann_study(case: RiemannCase, refines, examples: Path, directory: Path | None,
                  figures: bool = True, extra_figures: bool = True) -> Section:
    """Errors of ``case`` at ``refines`` x the deck's cells, orders 1 and 2, with checks
    and (``figures``) the order-2 profile figure at the deck's cells; ``extra_figures``
    adds, for the paper's problems, order 1 and order 2 at 3x the cells (Figs. 5, 6)."""
    sec = Section(case.key, case_title(case))
    name = f"Riemann {case.label}"
    problem, notes = load_quietly(examples / case.deck)
    notes = [n.replace(str(examples.resolve()), "examples").replace(str(examples), "examples")
             for n in notes]
    extra = bool(case.paper) and figures and extra_figures
    wanted = {(2, refines[0])}
    if extra:
        wanted |= {(1, refines[0]), (2, PAPER_FINE_REFINE)}
    runs = {}
    for order in (1, 2):
        for k in sorted(set(refines) | ({PAPER_FINE_REFINE} if extra and order == 2 else set())):
            dataset = figures and directory is not None and (order, k) in wanted
            runs[order, k] = riemann_errors(problem, order=order, refine=k, dataset=dataset)
    ns = [runs[1, k]["n_cells"] for k in refines]
    errors = {o: {q: [runs[o, k][f"L1_{q}"] for k in refines] for q in ("rho", "u", "p")}
              for o in (1, 2)}
    orders = {o: {q: observed_orders(ns, errors[o][q]) for q in ("rho", "u", "p")}
              for o in (1, 2)}
    exact = runs[1, refines[0]]["exact"]
    sec.data.update(problem=problem, ns=ns, errors=errors, orders=orders, exact=exact,
                    case=case, notes=notes)

    # order 2 more accurate than order 1
    worst = max(((errors[2][q][i] / errors[1][q][i], q, ns[i]) for q in ("rho", "u", "p")
                 for i in range(len(ns))), key=lambda r: r[0])
    sec.add(check(name, "order 2 more accurate than order 1", worst[0], "<", 1.0,
                  expectation="L1(order 2) / L1(order 1) < 1 for ρ, u, p at every N",
                  measured=f"largest ratio {worst[0]:.3f} ({worst[1]}, N = {worst[2]})"))
    # convergence
    lowest = min(((min(orders[o]["rho"]), o) for o in (1, 2)), key=lambda r: r[0])
    sec.add(check(name, "L1(ρ) falls at every refinement", lowest[0], ">", 0.0,
                  expectation="observed order of L1(ρ) > 0 between successive N, both orders",
                  measured=f"lowest observed order {lowest[0]:.2f} (order {lowest[1]})"))
    # no oscillations (pressure)
    fine = runs[2, refines[-1]]
    ref_p = fine["reference"]["p"]
    lo, hi = float(np.nanmin(ref_p)), float(np.nanmax(ref_p))
    jump = hi - lo
    p = fine["final"]["p"]
    overshoot = max(float(p.max()) - hi, lo - float(p.min()), 0.0) / jump
    sec.add(check(name, "no pressure oscillations (order 2, finest N)", 100 * overshoot, "<=",
                  3.0, unit="%",
                  expectation="p within the exact range ± 3 % of the pressure jump"))
    ref_rho = fine["reference"]["rho"]
    rlo, rhi = float(np.nanmin(ref_rho)), float(np.nanmax(ref_rho))
    rho = fine["final"]["rho"]
    sec.data["rho_excursion"] = max(float(rho.max()) - rhi, rlo - float(rho.min()), 0.0) / (
        rhi - rlo) if rhi > rlo else 0.0
    sec.data["p_overshoot"] = overshoot
    # the published star state
    if case.published:
        # Toro's table comes from his iterative solver (relative pressure tolerance 1e-6),
        # printed to about 6 digits: accept half a unit of the last digit or 1e-5 relative
        p_pub, u_pub, p_half, u_half, source = case.published
        p_tol = max(p_half, 1e-5 * abs(p_pub))
        u_tol = max(u_half, 1e-5 * abs(u_pub))
        sec.add(check(name, f"exact p* against {source}", exact.p_star, "within", (p_pub, p_tol),
                      digits=8, expectation=f"{p_pub:g} ± {p_tol:.2g} (half a unit of the "
                                            "last printed digit or 1e-5 relative)"))
        sec.add(check(name, f"exact u* against {source}", exact.u_star, "within", (u_pub, u_tol),
                      digits=8, expectation=f"{u_pub:g} ± {u_tol:.2g}"))
    # vacuum borders
    if exact.vacuum:
        opened = [runs[2, k]["open_vacuums"] for k in refines]
        sec.add(check(name, "the vacuum is open at t_end (order 2, every N)", min(opened), ">=", 1,
                      expectation="one open vacuum node at every N, as in the exact solution",
                      measured="open vacuum nodes: " + ", ".join(str(v) for v in opened)))
        dev, gap_err = [], []
        for k in refines:
            r = runs[2, k]
            dev.append(max(abs(r["x_minus"] - r["x_minus_exact"]),
                           abs(r["x_plus"] - r["x_plus_exact"])))
            gap_exact = r["x_plus_exact"] - r["x_minus_exact"]
            gap_err.append(abs((r["x_plus"] - r["x_minus"]) - gap_exact) / gap_exact)
        sec.data["vacuum_dev"] = dev
        sec.data["vacuum_gap_error"] = gap_err
        fine = runs[2, refines[-1]]
        tolerance = VACUUM_BORDER_TOLERANCE * (fine["x_plus_exact"] - fine["x_minus_exact"])
        sec.add(check(name, f"vacuum borders (order 2, N = {ns[-1]})", dev[-1], "<=", tolerance,
                      unit="m", expectation="both computed borders within "
                      f"{100 * VACUUM_BORDER_TOLERANCE:g} % of the exact gap of the exact "
                      "x0 + u*_left t and x0 + u*_right t",
                      measured=f"{dev[-1]:.3g} m (every N: "
                      + ", ".join(f"{v:.3g}" for v in dev) + ")"))
        falls = min(gap_err[i] - gap_err[i + 1] for i in range(len(gap_err) - 1))
        sec.add(check(name, "vacuum gap error falls at every refinement (order 2)", falls, ">",
                      0.0, expectation="|gap - exact gap| / exact gap smaller at every finer N",
                      measured="relative gap errors " + ", ".join(f"{v:.3f}" for v in gap_err)))
    # figures
    if figures and directory is not None:
        base = refines[0]
        r = runs[2, base]
        heading = f"{problem.title}\nE-MUSCL (order 2), N = {r['n_cells']}"
        sec.figures.append(Figure(_riemann_figure(r, problem, directory, f"{case.key}_o2.png",
                                                  heading),
                                  f"{case.label}: order 2, N = {r['n_cells']}, circles = cell "
                                  f"averages, line = exact solution"
                                  + (f" (the paper's {case.paper[0]})" if case.paper else "")))
        if extra:
            r = runs[1, base]
            heading = f"{problem.title}\nfirst-order Godunov (order 1), N = {r['n_cells']}"
            sec.figures.append(Figure(_riemann_figure(r, problem, directory,
                                                      f"{case.key}_o1.png", heading),
                                      f"{case.label}: order 1 (all slopes zero), "
                                      f"N = {r['n_cells']} (the paper's {case.paper[1]})"))
            r = runs[2, PAPER_FINE_REFINE]
            heading = f"{problem.title}\nE-MUSCL (order 2), N = {r['n_cells']} (mesh refinement)"
            sec.figures.append(Figure(_riemann_figure(r, problem, directory,
                                                      f"{case.key}_o2_fine.png", heading),
                                      f"{case.label}: order 2, N = {r['n_cells']} "
                                      f"(the paper's {case.paper[2]})"))
    _riemann_body(sec)
    if case.regions:
        region_study(sec, runs, refines, directory, figures)
    return sec


def _riemann_figure(run: dict, problem, directory: Path, name: str, title: str) -> str:
    """The profiles of ``run`` (a :func:`riemann_errors` result) over its exact solution."""
    from ..plot.verification import riemann_figure

    return riemann_figure(run["ds"], run["exact"], run["t"], problem.layers[0].x,
                          problem.layers[1].x, directory, name, title)


def _riemann_body(sec: Section) -> None:
    d = sec.data
    case, problem, exact = d["case"], d["problem"], d["exact"]
    lines = sec.body
    lines.append(f"Deck: `examples/{case.deck}`. {problem.title}. Exact waves: "
                 f"{case.structure}.")
    lines.append("")
    if case.note:
        lines += [case.note, ""]
    rows = []
    for i, layer in enumerate(problem.layers):
        st = layer.state
        rows.append([("left" if i == 0 else "right"), layer.material,
                     f"[{format_value(layer.x[0], 4)}, {format_value(layer.x[1], 4)}]",
                     layer.cells, format_value(st.rho, 6), format_value(st.u, 6),
                     format_value(st.p, 6)])
    lines += markdown_table(["side", "material", "x (m)", "cells", "ρ (kg/m³)", "u (m/s)",
                            "p (Pa)"], rows)
    lines.append("")
    star = (f"p* = {format_value(exact.p_star, 6)} Pa, "
            + (f"u* = {format_value(exact.u_star, 6)} m/s" if exact.u_star is not None else
               f"vacuum between u*_left = {format_value(exact.u_star_left, 6)} and u*_right = "
               f"{format_value(exact.u_star_right, 6)} m/s")
            + f"; t_end = {format_value(problem.t_end, 4)} s.")
    lines.append("Exact star state (emuscl's exact solver): " + star)
    for note in d["notes"]:
        lines.append(f"Deck note: {note}")
    lines.append("")
    rows = []
    for i, n in enumerate(d["ns"]):
        row = [n]
        for q in ("rho", "u", "p"):
            for o in (1, 2):
                row.append(format_value(d["errors"][o][q][i]))
        rows.append(row)
    lines += markdown_table(["N", "L1(ρ) o1", "L1(ρ) o2", "L1(u) o1", "L1(u) o2", "L1(p) o1",
                            "L1(p) o2"], rows)
    lines.append("")
    rows = []
    for i in range(len(d["ns"]) - 1):
        row = [f"{d['ns'][i]} → {d['ns'][i + 1]}"]
        for q in ("rho", "u", "p"):
            for o in (1, 2):
                row.append(f"{d['orders'][o][q][i]:.2f}")
        rows.append(row)
    lines += markdown_table(["N", "order(ρ) o1", "order(ρ) o2", "order(u) o1", "order(u) o2",
                            "order(p) o1", "order(p) o2"], rows)
    lines.append("")
    extra = (f"Order 2 on the finest mesh: pressure overshoot "
             f"{100 * d['p_overshoot']:.2f} % of the pressure jump; density excursion beyond "
             f"the exact range {100 * d['rho_excursion']:.1f} % of the density range.")
    if "vacuum_dev" in d:
        extra += (" Vacuum border error (order 2), m: "
                  + ", ".join(f"{v:.3g}" for v in d["vacuum_dev"])
                  + "; relative error of the gap: "
                  + ", ".join(f"{v:.3f}" for v in d["vacuum_gap_error"]) + ".")
    lines.append(extra)


_SMOOTH_LABELS = {"gas": "ideal gas (γ = 1.4, isentrope)", "water": "water (Tait)",
                  "solid": "steel (elastic branch)"}


def smooth_study(ns, directory: Path | None, figures: bool = True) -> Section:
    """The order study of :func:`smooth_errors` for gas, water and the elastic solid."""
    sec = Section("smooth", "Smooth simple waves: order of accuracy")
    rows, panels = [], []
    for case in ("gas", "water", "solid"):
        errs = {o: [smooth_errors(case, n, o)["L1_V"] for n in ns] for o in (1, 2)}
        ords = {o: observed_orders(ns, errs[o]) for o in (1, 2)}
        name = f"smooth {case}"
        label = _SMOOTH_LABELS[case]
        sec.add(check(name, f"{label}, order 2: observed order of L1(V)", min(ords[2]), ">=", 1.8,
                      digits=3, expectation="≥ 1.8 between every pair of N",
                      measured="lowest " + f"{min(ords[2]):.2f} (" + ", ".join(
                          f"{o:.2f}" for o in ords[2]) + ")"))
        first = ords[1][1:] if len(ords[1]) > 1 else ords[1]
        sec.add(check(name, f"{label}, order 1: observed order of L1(V)", min(first), "between",
                      (0.8, 1.2), expectation="in [0.8, 1.2]"
                      + (" beyond the coarsest pair" if len(ords[1]) > 1 else ""),
                      measured=", ".join(f"{o:.2f}" for o in ords[1])))
        sec.add(check(name, f"{label}: order 2 error / order 1 error at N = {ns[-1]}",
                      errs[2][-1] / errs[1][-1], "<", 0.1))
        for i, n in enumerate(ns):
            rows.append([_SMOOTH_LABELS[case], n, format_value(errs[1][i]),
                         format_value(errs[2][i]),
                         "" if i == 0 else f"{ords[1][i - 1]:.2f}",
                         "" if i == 0 else f"{ords[2][i - 1]:.2f}"])
        panels.append((_SMOOTH_LABELS[case], ns, errs))
    sec.body.append(
        "A right-moving simple wave of the p-system (`V_t = u_mu`, `u_t = -P(V)_mu`) on a "
        "single-valued curve P(V): the isentrope of an ideal gas, the Tait curve of water, "
        "the elastic branch of steel. Its exact solution is known by characteristics until "
        "it breaks; the run stops at a quarter of the domain's crossing time, before that. "
        "Cell averages of the specific volume V are compared with exact cell averages "
        "(6-point Gauss quadrature), L1 over the mass coordinate. Domain: 1 m of material "
        "at rest at the reference state, a sin⁴ bump of relative amplitude 2 % (gas), "
        "0.2 % (water), 0.1 % (steel), transmissive ends, CFL 0.8.")
    sec.body.append("")
    sec.body += markdown_table(["material", "N", "L1(V) order 1", "L1(V) order 2",
                               "observed o1", "observed o2"], rows)
    if figures and directory is not None:
        from ..plot.verification import convergence_figure

        sec.figures.append(Figure(convergence_figure(
            panels, directory, "smooth_convergence.png",
            "Smooth simple waves: L1 error of V against N", "L1(V) (m³/kg · kg/m²)"),
            "Smooth simple waves: L1(V) against N; dotted lines show slopes N^-1 and N^-2."))
    return sec
