"""The benchmarks run at tiny sizes so that they cannot rot (timings are not asserted)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("script", ["bench_scheme.py", "bench_riemann.py", "profile_step.py",
                                    "bench_plots.py", "cold_compile.py"])
def test_benchmark_quick(script):
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), "--quick"],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip()


def test_profile_step_of_a_deck():
    """``profile_step.py --deck``: the passes of any deck (here a solid with a vacuum)."""
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "profile_step.py"),
                           "--deck", "examples/riemann_I.toml", "--prerun", "5", "--steps", "5"],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith("riemann_I.toml, ")
    assert "nodes" in proc.stdout and "total" in proc.stdout
