"""``emuscl verify [--quick] [-o DIR]``: the verification suite and its report.

Runs :func:`emuscl.verify.run_suite`, writes ``DIR/report.md`` (default
``verification_report/``) with its figures, prints every failed check and a summary;
the exit code is 0 when every check passed and 1 otherwise.
"""

from __future__ import annotations

import sys
from pathlib import Path

#: The library module the command runs (a build without it reports the command unavailable).
LIBRARY = "emuscl.verify"

DEFAULT_DIRECTORY = "verification_report"


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("verify", help="verification report against exact solutions",
                              description="Compare numerical and exact Riemann solutions: "
                              "error norms, observed orders, a report.")
    p.add_argument("--quick", action="store_true", help="coarser meshes, fewer cases")
    p.add_argument("-o", "--output", metavar="DIR", help="directory for the report")


def main(args) -> int:
    """Run the suite, write the report; 0 if every check passed, 1 otherwise."""
    from ..verify import exit_code, run_suite, write_report

    directory = Path(args.output or DEFAULT_DIRECTORY)

    def log(text):
        print(f"emuscl verify: {text}", flush=True)

    result = run_suite(directory, quick=args.quick, log=log)
    path = write_report(result)
    checks = result.checks
    failed = [c for c in checks if not c.passed]
    for c in failed:
        print(f"FAIL  {c.section}: {c.name}: expected {c.expectation}, measured {c.measured}",
              file=sys.stderr)
    print(f"emuscl verify: {len(checks) - len(failed)} of {len(checks)} checks passed in "
          f"{result.seconds:.0f} s; report: {path}")
    return exit_code(checks)
