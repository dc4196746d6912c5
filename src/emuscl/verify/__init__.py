"""Verification against exact solutions: error norms, convergence studies, the report.

Two families of exact solutions are used:

* Riemann problems: the exact solver (:mod:`emuscl.riemann.solution`) sampled at the
  cells' mass coordinates; the L1 norm is taken over x, ``sum |q_j - q(mu_j)| dx_j``.
* Smooth simple waves: a right-moving simple wave of the p-system on an isentrope (gas),
  the Tait curve (water) or the elastic branch (solid below yield), known exactly by
  characteristics until it breaks (:mod:`.waves`).

On top of these norms sits the verification suite (:func:`run_suite`, ``emuscl verify
[--quick] [-o DIR]`` through :mod:`emuscl.cli.verify`): every Riemann problem of
:data:`RIEMANN_CASES` at three or more resolutions and both orders, the smooth-wave order
study, conservation audits, the gravity checks (a hydrostatic column at rest, the energy
with its potential), cylindrical and spherical symmetry (Noh's implosion, the Sedov-Taylor
blast wave, an acoustic pulse through the centre: :mod:`.geometry`), the paper's Sections 6.2 and 6.3, Taylor's air-backed plate
against its closed form and the water-hammer and laminated-plate examples, each judged by
:func:`check` against a stated expectation; :func:`write_report` writes ``report.md``
and its PNG figures (drawn by :mod:`emuscl.plot.verification`). The exit code is 0 when
every check passes and 1 otherwise.

Modules: :mod:`.waves` (simple waves), :mod:`.norms` (error norms, observed orders),
:mod:`.cases` (the problems), :mod:`.checks` (checks, sections, formatting),
:mod:`.convergence`, :mod:`.conservation`, :mod:`.gravity`, :mod:`.geometry`,
:mod:`.paper`, :mod:`.underwater` (the studies; the exact solutions of the geometry study
in :mod:`.exact_noh`, :mod:`.exact_sedov`, :mod:`.exact_pulse`), :mod:`.report` (the
suite and the Markdown report).
"""

from .cases import RIEMANN_CASES, RiemannCase, examples_dir, with_frames
from .checks import Check, Figure, Section, check, exit_code
from .conservation import conservation_audits
from .convergence import riemann_study, smooth_study
from .norms import observed_orders, riemann_errors, smooth_errors
from .paper import section_62, section_63
from .report import (FULL_REFINES, FULL_SMOOTH_N, QUICK_REFINES, QUICK_SMOOTH_N, REPORT_HEADING,
                     REPORT_NAME, SuiteResult, headline_table, prepare_directory, run_suite,
                     write_report)
from .waves import SMOOTH_CASES, SimpleWave, smooth_wave

__all__ = [
    "Check", "FULL_REFINES", "FULL_SMOOTH_N", "Figure", "QUICK_REFINES", "QUICK_SMOOTH_N",
    "REPORT_HEADING", "REPORT_NAME", "RIEMANN_CASES", "RiemannCase", "SMOOTH_CASES", "Section",
    "SimpleWave", "SuiteResult", "check", "conservation_audits", "examples_dir", "exit_code",
    "headline_table", "observed_orders", "prepare_directory", "riemann_errors",
    "riemann_study", "run_suite", "section_62", "section_63", "smooth_errors", "smooth_study",
    "smooth_wave", "with_frames", "write_report",
]
