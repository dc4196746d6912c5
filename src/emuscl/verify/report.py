"""The verification suite and its report: :func:`run_suite` runs every study and
:func:`write_report` writes ``report.md`` next to the PNG figures.
"""

from __future__ import annotations

import datetime
import os
import platform
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from ..errors import InputError, package_version
from .cases import RIEMANN_CASES, case_title, examples_dir
from .checks import Check, Section, exit_code, format_value, markdown_table
from .conservation import conservation_audits
from .convergence import riemann_study, smooth_study
from .geometry import geometry_study
from .gravity import gravity_study
from .mgrstudy import mgr_study
from .paper import section_62, section_63
from .underwater import taylor_plate_study, underwater_examples

#: The report's file name inside the output directory.
REPORT_NAME = "report.md"
#: The report's first line (also how an existing report is recognised before cleaning).
REPORT_HEADING = "# emuscl verification report"


@dataclass
class SuiteResult:
    """The sections of one run of the suite, its mode, directory and wall time."""

    quick: bool
    output: Path
    sections: list
    seconds: float = 0.0

    @property
    def checks(self) -> list:
        return [c for s in self.sections for c in s.checks]

    @property
    def passed(self) -> bool:
        return exit_code(self.checks) == 0


#: Refinement factors of the Riemann study (x the decks' 100 cells).
FULL_REFINES = (1, 2, 4, 8)
QUICK_REFINES = (1, 2, 4)
FULL_SMOOTH_N = (100, 200, 400, 800)
QUICK_SMOOTH_N = (100, 200, 400)


def prepare_directory(directory: Path) -> None:
    """Create ``directory``; remove the figures of a report written there before."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{directory}: cannot create the report directory: "
                         f"{exc.strerror or exc}") from None
    old = directory / REPORT_NAME
    if old.is_file():
        try:
            text = old.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            return
        if text.startswith(REPORT_HEADING):
            for name in set(re.findall(r"\]\(([\w.-]+\.png)\)", text)):
                try:
                    (directory / name).unlink()
                except OSError:
                    pass


def _failed_section(key: str, title: str, exc: BaseException, seconds: float) -> Section:
    """The section of a study that raised ``exc``: one failed check."""
    sec = Section(key, title, seconds=seconds)
    message = " ".join(f"{type(exc).__name__}: {exc}".split())
    sec.add(Check(title, "the study ran to the end", "completes without an error", message, False))
    sec.body.append(f"The study failed: `{message}`")
    return sec


def run_suite(directory, quick: bool = False, log=None) -> SuiteResult:
    """Run every study, write the figures into ``directory`` and return the results
    (:func:`write_report` writes the Markdown). ``log(text)`` reports progress."""
    log = log or (lambda text: None)
    directory = Path(directory)
    examples = examples_dir()
    prepare_directory(directory)
    wall = time.perf_counter()
    refines = QUICK_REFINES if quick else FULL_REFINES
    cases = [c for c in RIEMANN_CASES if c.quick or not quick]
    sections: list[Section] = []

    def run(key, title, function, *args, **kwargs):
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sec = function(*args, **kwargs)
            sec.seconds = time.perf_counter() - start
        except (KeyboardInterrupt, InputError):
            raise
        except Exception as exc:  # a failed study is a failed check, the rest still runs
            sec = _failed_section(key, title, exc, time.perf_counter() - start)
        failed = sum(not c.passed for c in sec.checks)
        log(f"{title}: {len(sec.checks)} checks, {failed} failed ({sec.seconds:.1f} s)")
        sections.append(sec)
        return sec

    for case in cases:
        sec = run(case.key, case_title(case), riemann_study, case, refines,
                  examples, directory, figures=bool(case.paper) or not quick,
                  extra_figures=not quick)
        sec.data.setdefault("case", case)
    run("smooth", "Smooth simple waves: order of accuracy", smooth_study,
        QUICK_SMOOTH_N if quick else FULL_SMOOTH_N, directory)
    run("conservation", "Conservation audits", conservation_audits, examples)
    run("mie_gruneisen", "Mie-Grueneisen solids", mgr_study, quick)
    run("gravity", "Gravity: hydrostatic column and energy", gravity_study)
    run("geometry", "Geometry: Noh, Sedov-Taylor, acoustic pulse", geometry_study, directory,
        figures=not quick)
    run("section_6_2", "Section 6.2: water-rock-air (Fig. 8)", section_62, examples, directory,
        xt=not quick)
    run("section_6_3", "Section 6.3: explosion-steel-water-gas (Fig. 10)", section_63, examples,
        directory, refinement=not quick, xt=not quick)
    run("taylor_plate", "Taylor's air-backed plate", taylor_plate_study, examples, directory,
        figures=not quick)
    if not quick:
        run("underwater_examples", "Water hammer and laminated plate", underwater_examples,
            examples, directory)
    riemann = [s for s in sections if "errors" in s.data]
    if riemann:
        start = time.perf_counter()
        try:
            from ..plot.verification import convergence_figure

            panels = [(s.data["case"].label, s.data["ns"],
                       {o: s.data["errors"][o]["rho"] for o in (1, 2)}) for s in riemann]
            name = convergence_figure(panels, directory, "riemann_convergence.png",
                                       "Riemann problems: L1 error of ρ against N",
                                       "L1(ρ) (kg/m²)", slopes=(0.5, 1.0))
            riemann[0].data["convergence_figure"] = name
        except Exception as exc:  # pragma: no cover - a figure never fails the suite
            log(f"convergence figure skipped: {exc}")
        riemann[0].seconds += time.perf_counter() - start
    return SuiteResult(quick=quick, output=directory, sections=sections,
                       seconds=time.perf_counter() - wall)


def _check_rows(checks) -> list[str]:
    """The table of a section's checks."""
    rows = [[c.name, c.expectation, c.measured, "pass" if c.passed else "**FAIL**"]
            for c in checks]
    return markdown_table(["check", "expectation", "measured", "result"], rows)


def _headline_rows(riemann) -> list[list]:
    """One row per Riemann problem and N: L1(ρ) and the observed orders of both orders."""
    rows = []
    for s in riemann:
        d = s.data
        for i, n in enumerate(d["ns"]):
            o1 = "" if i == 0 else f"{d['orders'][1]['rho'][i - 1]:.2f}"
            o2 = "" if i == 0 else f"{d['orders'][2]['rho'][i - 1]:.2f}"
            rows.append([d["case"].label if i == 0 else "", d["case"].materials if i == 0 else "",
                         n, format_value(d["errors"][1]["rho"][i]),
                         format_value(d["errors"][2]["rho"][i]), o1, o2])
    return rows


def headline_table(result: SuiteResult) -> list[str]:
    """The Markdown table problem | N | L1(ρ) orders 1 and 2 | observed orders."""
    riemann = [s for s in result.sections if "errors" in s.data]
    return markdown_table(["problem", "materials", "N", "L1(ρ) order 1", "L1(ρ) order 2",
                          "observed order 1", "observed order 2"], _headline_rows(riemann))


def write_report(result: SuiteResult) -> Path:
    """Write ``report.md`` into the result's directory; returns its path."""
    checks = result.checks
    failed = [c for c in checks if not c.passed]
    riemann = [s for s in result.sections if "errors" in s.data]
    others = [s for s in result.sections if "errors" not in s.data]
    mode = "quick (`emuscl verify --quick`)" if result.quick else "full (`emuscl verify`)"
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out = [REPORT_HEADING, ""]
    if failed:
        out.append(f"**Result: {len(failed)} of {len(checks)} checks FAILED.**")
    else:
        out.append(f"**Result: all {len(checks)} checks passed.**")
    out += ["", f"Mode: {mode}. emuscl {package_version()}, Python {platform.python_version()}, "
                f"NumPy {np.__version__}, Numba {numba.__version__}; {now}; wall time "
                f"{result.seconds:.0f} s ({os.cpu_count()} CPUs; the time includes Numba "
                "compilation when its caches are cold).", ""]
    out += [
        "This report compares emuscl's Lagrangian E-MUSCL scheme (Tang & Sotiropoulos, "
        "J. Comput. Phys. 151 (1999), \"the paper\"; equation numbers are the paper's) "
        "with exact solutions. Every check states its expectation and is marked pass or "
        "FAIL; `emuscl verify` exits with status 1 when any check fails.", "",
        "*Definitions.* Order 1 is the first-order Godunov scheme (all slopes zero, the "
        "paper's Fig. 5), order 2 the E-MUSCL scheme. N is the total number of cells. The "
        "L1 error of a quantity q is `sum_j |q_j - q_exact(mu_j, t)| dx_j` over the cells "
        "at the final time, with the exact solution sampled at the cells' centres in the "
        "mass coordinate mu (kg/m², SI units of q times m). The observed order between two "
        "meshes is `log(e_k / e_k+1) / log(N_k+1 / N_k)`. For discontinuous solutions the "
        "L1 error of a convergent scheme falls like N^-1/2 to N^-1 (contacts and shocks); "
        "only the smooth problems can show second order.", ""]
    out += ["## Summary", ""]
    rows = [[f"[{s.title}](#{_anchor(s.title)})", len(s.checks),
             sum(c.passed for c in s.checks), sum(not c.passed for c in s.checks),
             f"{s.seconds:.1f}"] for s in result.sections]
    out += markdown_table(["study", "checks", "passed", "failed", "time (s)"], rows)
    out.append("")
    if failed:
        out += ["### Failed checks", ""]
        rows = [[c.section, c.name, c.expectation, c.measured] for c in failed]
        out += markdown_table(["study", "check", "expectation", "measured"], rows)
        out.append("")
    if riemann:
        out += ["## Riemann problems: headline", "",
                "L1(ρ) for both orders at every N and the observed order from the "
                "previous N. Every problem runs at "
                + ", ".join(str(n) for n in riemann[0].data["ns"]) + " cells (the decks' "
                "cells times " + ", ".join(str(k) for k in
                                           (QUICK_REFINES if result.quick else FULL_REFINES))
                + ").", ""]
        out += headline_table(result)
        out.append("")
        name = riemann[0].data.get("convergence_figure")
        if name:
            out += [f"![Riemann problems: L1(ρ) against N]({name})", "",
                    "*L1(ρ) against N for every Riemann problem; dotted lines show slopes "
                    "N^-1/2 and N^-1.*", ""]
        out += ["## 1. Riemann problems", "",
                "Each problem is a two-layer deck under `examples/` (run it with `emuscl "
                "run`, or get its exact solution with `emuscl riemann --json`). The ends are "
                "transmissive and far enough away that no wave reaches them by t_end, so the "
                "exact solution of the infinite problem applies. Figures: order 2 (and for "
                "the paper's problems order 1 and 3x the cells, as the paper's Figs. 5 and "
                "6) at the final time, cells as circles over the exact solution.", ""]
        for s in riemann:
            out += _section_markdown(s, level=3)
    numbers = {"smooth": "2", "conservation": "3", "section_6_2": "4", "section_6_3": "5"}
    for s in others:
        prefix = numbers.get(s.key)
        out += _section_markdown(s, level=2, prefix=f"{prefix}. " if prefix else "")
    out += ["## Run times", ""]
    out += markdown_table(["study", "time (s)"],
                          [[s.title, f"{s.seconds:.1f}"] for s in result.sections]
                          + [["total", f"{result.seconds:.1f}"]])
    out.append("")
    path = result.output / REPORT_NAME
    try:
        path.write_text("\n".join(out), encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot write the report: {exc.strerror or exc}") from None
    return path


def _anchor(title: str) -> str:
    """GitHub's heading anchor of ``title``."""
    text = title.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _section_markdown(sec: Section, level: int, prefix: str = "") -> list[str]:
    """A section's heading, body, figures and check table."""
    out = ["#" * level + f" {prefix}{sec.title}", ""]
    out += sec.body
    out.append("")
    for fig in sec.figures:
        caption = fig.caption.rstrip(".")
        out += [f"![{caption}]({fig.file})", "", f"*{caption}.*", ""]
    if sec.checks:
        out += _check_rows(sec.checks)
        out.append("")
    return out
