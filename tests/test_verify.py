"""The verification suite and report (issue: `emuscl verify`)."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl import verify
from emuscl.deck import load_deck
from emuscl.verify import Section, SuiteResult, check, exit_code, riemann_errors

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


# ---------------------------------------------------------------- the check helper


@pytest.mark.parametrize("value, relation, bound, passed", [
    (1.95, ">=", 1.8, True),
    (1.75, ">=", 1.8, False),
    (0.5, "<", 1.0, True),
    (1.0, "<", 1.0, False),
    (1.0, "<=", 1.0, True),
    (2.0, ">", 1.0, True),
    (1691.6470, "within", (1691.64, 0.0169), True),
    (1691.6470, "within", (1691.64, 0.005), False),
    (1.0, "between", (0.8, 1.2), True),
    (1.3, "between", (0.8, 1.2), False),
    (True, "is", True, True),
    (False, "is", True, False),
])
def test_check_relations(value, relation, bound, passed):
    c = check("unit", "case", value, relation, bound)
    assert c.passed is passed
    assert c.section == "unit" and c.name == "case" and c.expectation and c.measured


def test_a_deliberately_failing_expectation_is_marked_failed():
    failing = check("unit", "deliberately failing", 2.0, "<=", 1.0)
    assert not failing.passed
    assert failing.expectation == "≤ 1" and failing.measured == "2"
    ok = check("unit", "fine", 0.5, "<=", 1.0)
    assert exit_code([ok]) == 0
    assert exit_code([ok, failing]) == 1
    assert exit_code([]) == 1  # nothing verified is not a pass


@pytest.mark.parametrize("value", [math.nan, math.inf, None, "text"])
def test_non_finite_or_missing_values_fail(value):
    assert not check("unit", "bad", value, "<=", 1.0).passed
    assert not check("unit", "bad", value, ">=", 0.0).passed


def test_unknown_relation_is_an_error():
    with pytest.raises(ValueError):
        check("unit", "x", 1.0, "~", 1.0)


def test_report_shows_failures_and_the_cli_contract(tmp_path):
    sec = Section("demo", "Demo study")
    sec.add(check("Demo study", "passes", 0.5, "<", 1.0))
    sec.add(check("Demo study", "deliberately failing", 2.0, "<=", 1.0))
    result = SuiteResult(quick=True, output=tmp_path, sections=[sec], seconds=1.0)
    assert not result.passed
    path = verify.write_report(result)
    text = path.read_text(encoding="utf-8")
    assert text.startswith(verify.REPORT_HEADING)
    assert "**Result: 1 of 2 checks FAILED.**" in text
    assert "| deliberately failing | ≤ 1 | 2 | **FAIL** |" in text
    assert "### Failed checks" in text


def test_report_directory_is_cleaned_of_its_own_old_figures(tmp_path):
    (tmp_path / "old.png").write_bytes(b"x")
    (tmp_path / "mine.png").write_bytes(b"x")
    (tmp_path / verify.REPORT_NAME).write_text(verify.REPORT_HEADING + "\n\n![a](old.png)\n")
    verify.prepare_directory(tmp_path)
    assert not (tmp_path / "old.png").exists()
    assert (tmp_path / "mine.png").exists()  # not named by the old report: kept


def test_the_example_decks_are_found_in_the_source_tree(monkeypatch, tmp_path):
    monkeypatch.delenv("EMUSCL_EXAMPLES", raising=False)
    monkeypatch.chdir(tmp_path)  # not through ./examples
    assert verify.examples_dir().resolve() == EXAMPLES.resolve()


def test_importing_the_verification_draws_nothing():
    """matplotlib is imported by emuscl.plot only, when a figure is drawn."""
    code = "import sys, emuscl.verify; print('matplotlib' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "False"


# ---------------------------------------------------------------- the fast error path


def test_fast_path_gives_the_same_errors_as_a_full_run():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        problem = load_deck(EXAMPLES / "riemann_I.toml")
    a = riemann_errors(problem, order=2)
    b = riemann_errors(problem, order=2, dataset=False)
    assert b["ds"] is None and a["ds"] is not None
    assert a["steps"] == b["steps"]
    for key in ("L1_rho", "L1_u", "L1_p", "x_minus", "x_plus", "t"):
        assert a[key] == b[key], key
    assert a["open_vacuums"] == b["open_vacuums"] == 1
    np.testing.assert_array_equal(a["final"]["p"], b["final"]["p"])


def test_every_riemann_case_deck_exists_and_is_a_riemann_deck():
    from emuscl.deck import is_riemann_deck

    keys = [c.key for c in verify.RIEMANN_CASES]
    assert len(keys) == len(set(keys))
    assert any(c.quick for c in verify.RIEMANN_CASES)
    for case in verify.RIEMANN_CASES:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            problem = load_deck(EXAMPLES / case.deck)
        assert is_riemann_deck(problem), case.deck
        assert problem.total_cells == 100, case.deck


def test_toro_decks_reproduce_the_published_star_states():
    from emuscl.deck import riemann_layers
    from emuscl.riemann.solution import solve

    for case in verify.RIEMANN_CASES:
        if not case.published:
            continue
        problem = load_deck(EXAMPLES / case.deck)
        exact = solve(*riemann_layers(problem))
        p_pub, u_pub, p_half, u_half, _ = case.published
        assert abs(exact.p_star - p_pub) <= max(p_half, 1e-5 * abs(p_pub)), case.key
        assert abs(exact.u_star - u_pub) <= max(u_half, 1e-5 * abs(u_pub)), case.key


# ---------------------------------------------------------------- the command


def test_verify_quick_writes_a_report_and_exits_0(tmp_path):
    out = tmp_path / "report"
    proc = subprocess.run([sys.executable, "-m", "emuscl", "verify", "--quick", "-o", str(out)],
                          capture_output=True, text=True, timeout=600)
    report = out / "report.md"
    assert report.is_file(), proc.stderr
    text = report.read_text(encoding="utf-8")
    # the exit code follows the checks: 0 exactly when the report says all passed
    all_passed = "**Result: all " in text
    assert proc.returncode == (0 if all_passed else 1), proc.stdout + proc.stderr
    assert proc.returncode == 0, proc.stderr  # and on a healthy build every quick check passes
    # the headline table and the per-check tables
    assert "| problem | materials | N | L1(ρ) order 1 | L1(ρ) order 2 |" in text
    assert "| check | expectation | measured | result |" in text
    headline = r"^\| Paper \(I\) \| steel \\\| steel \| 100 \| ([0-9.e+-]+) \| ([0-9.e+-]+) \|"
    rows = re.findall(headline, text, flags=re.M)
    assert rows and float(rows[0][1]) < float(rows[0][0])  # order 2 below order 1
    pngs = sorted(out.glob("*.png"))
    assert pngs
    for name in re.findall(r"\]\(([\w.-]+\.png)\)", text):
        assert (out / name).is_file(), name  # every figure the report names exists
    assert "report:" in proc.stdout
