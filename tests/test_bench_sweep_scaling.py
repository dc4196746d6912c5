"""Smoke test of benchmarks/sweep_scaling.py (timings are not asserted): its sweep is the
flyer-plate example's with 10 thicknesses at the example's cell size, its report has the
one-line summary, and ``--quick`` runs the loop, 1 and 2 workers without writing."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "sweep_scaling.py"
RESULTS = ROOT / "benchmarks" / "results" / "sweep_scaling.md"


def _module():
    spec = importlib.util.spec_from_file_location("emuscl_bench_sweep_scaling", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_sweep_is_the_examples_with_ten_cases():
    bench = _module()
    sweep = bench.load(bench.CASES)
    assert len(sweep.cases) == 10
    example = __import__("emuscl.sweep", fromlist=["load_sweep"]).load_sweep(
        ROOT / "examples" / "sweep_plate_thickness.toml")
    assert sweep.metric_names == example.metric_names
    assert sweep.deck_text == example.deck_text
    for case in sweep.cases:
        thickness = case.overrides["layers[1].x[1]"]
        assert case.overrides["layers[1].cells"] == round(thickness / bench.CELL_SIZE)
    thicknesses = [c.overrides["layers[1].x[1]"] for c in sweep.cases]
    assert thicknesses == sorted(set(thicknesses))


def test_summary_and_markdown_say_what_is_met():
    bench = _module()
    report = {"cases": 10, "repeat": 3, "loop": 2.0, "one": 2.1, "two": 1.5,
              "inside_one": 1.95, "rounds": [(2.0, 2.1, 1.5)], "ratio": 1.4,
              "overhead": 0.01, "outside_tasks": 0.015, "load_start": "0.10 0.20 0.30",
              "load_end": "0.40 0.50 0.60", "date": "2026-12-17", "machine": "3.11, 2 cores"}
    line = bench.summary(report)
    assert line.startswith("sweep_scaling: 10 cases:")
    assert "2/1 workers 1.40 (target >= 1.7: not met)" in line
    assert "+10.0 ms/case vs the loop (target < 20: met)" in line
    text = bench.markdown(report)
    assert "| Dask, 2 workers | 1.500 | 6.67 |" in text and line in text
    assert "load average 0.10 0.20 0.30 at the start" in text


def test_the_overhead_in_cpu_time_is_reported_with_its_parts():
    bench = _module()
    report = {"cases": 10, "repeat": 3, "loop": 2.0, "one": 1.9, "two": 1.0,
              "inside_one": 1.85, "rounds": [(2.0, 1.9, 1.0)], "ratio": 1.9,
              "overhead": -0.01, "outside_tasks": 0.005, "cpu_overhead": 0.0125,
              "client_cpu": 0.006, "worker_outside_cpu": 0.004, "task_cpu_one": 0.190,
              "task_cpu_loop": 0.1875, "bookkeeping": 0.002,
              "load_start": "3.10 3.20 3.30", "load_end": "3.40 3.50 3.60",
              "date": "2026-12-17", "machine": "3.11, 2 cores"}
    line = bench.summary(report)
    assert "(target < 20: not measurable (negative))" in line
    assert ("in CPU time +12.5 ms/case (target < 20: met; this process beyond the "
            "bookkeeping 6.0, the worker beyond the tasks 4.0; a task 190.0 in the worker, "
            "187.5 in the loop)") in line
    report["cpu_overhead"] = 0.025
    assert "in CPU time +25.0 ms/case (target < 20: not met;" in bench.summary(report)
    text = bench.markdown(report)
    assert "2.0 ms/case outside run_case (the manifest, sweep.nc)" in text
    assert "in CPU time +25.0 ms/case; 5.0 ms/case outside the tasks" in text


def test_the_loop_does_the_sweeps_bookkeeping(tmp_path):
    """The loop writes what run_sweep writes (a manifest line per case, sweep.nc), so the
    loop-vs-Dask difference is Dask's alone."""
    bench = _module()
    from emuscl import sweep as sw

    deck = (bench.EXAMPLE.parent / "sweep_flyer_plate_deck.toml").read_text()
    (tmp_path / "deck.toml").write_text(deck.replace("t_end = 1.4e-5", "t_end = 1.0e-7"))
    text = bench.sweep_text(1)
    base = text.splitlines()[0]
    assert base.startswith("base = ")
    sweep = sw.parse_sweep(text.replace(base, f'base = "{(tmp_path / "deck.toml").as_posix()}"'),
                           "s.toml", tmp_path)
    timing = bench.time_loop(sweep, tmp_path)
    assert timing["wall"] >= timing["task_time"] > 0 and timing["cpu"] >= timing["task_cpu"] > 0
    (out,) = tmp_path.glob("loop-*")
    lines = (out / "manifest.jsonl").read_text().splitlines()
    assert len(lines) == 1 and '"status": "ok"' in lines[0]
    assert sw.open_sweep(out / "sweep.nc")["status"].values.tolist() == ["ok"]


@pytest.mark.slow
def test_quick_run(tmp_path):
    before = RESULTS.stat().st_mtime_ns if RESULTS.exists() else None
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    summary = [line for line in proc.stdout.splitlines() if line.startswith("sweep_scaling:")]
    assert summary and "2 cases" in summary[-1] and "2/1 workers" in summary[-1]
    assert "| Dask, 1 worker |" in proc.stdout
    assert (RESULTS.stat().st_mtime_ns if RESULTS.exists() else None) == before
