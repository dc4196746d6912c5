"""docs/performance.md as benchmarks/bench_scheme.py rebuilds it: sections not measured
again are kept word for word, and the issue-18 target table reads the kept sections."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

OLD = """# Performance

Machine: x.

## Two cores (Sod, 10^5 cells, 100 steps from t = 0, 11 interleaved runs each)

- best runs: one thread 0.330 s, two threads 0.191 s: speed-up 1.73 (target >= 1.7); results bitwise equal: True

## Growth (Sod to t = 0.05, one thread; best of 3 up to 16,000 cells, one run above)

| cells | wall (s) | peak traced memory (MB) |
|---:|---:|---:|
| 1000 | 0.016 | 0.93 |

Fitted log-log slope of time: 1.97 (target 2.0 +- 0.15); of memory: 0.97 (linear = 1).
"""


def _bench():
    spec = importlib.util.spec_from_file_location("emuscl_bench_scheme",
                                                  ROOT / "benchmarks" / "bench_scheme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_kept_sections_and_the_target_table():
    bench = _bench()
    flag = dict(warm=0.8, warm_cpu=0.9, cold=12.5, cold_cpu=19.0, cold_one_core=17.0,
                cold_one_core_cpu=16.5, steps=11918, load="0.50 0.60 0.70")
    page = bench.markdown({"flagship": flag}, OLD)
    blocks = bench.page_blocks(OLD)
    for heading, block in blocks.items():
        assert block in page, heading
    assert "- warm: 0.80 s of stepping (11918 steps; target < 1 s)" in page
    table = page[page.index(bench.TARGETS_HEADING):]
    assert "| flagship, warm stepping | < 1 | 0.80 s | yes |" in table
    assert "| flagship, cold (empty Numba cache, two cores) | < 10 | 12.5 s (CPU 19.0 s) | no |" in table
    assert "| 1.73, bitwise equal: True | yes |" in table
    assert "| O(N^2) growth: log-log slope of time | 2.0 +- 0.15 | 1.97 | yes |" in table
    # rebuilt from its own output, the flagship's numbers come back from the kept block
    again = bench.markdown({}, page)
    assert "| flagship, warm stepping | < 1 | 0.80 s | yes | below (load 0.50 0.60 0.70) |" in again


def test_unknown_section_is_refused():
    bench = _bench()
    with pytest.raises(SystemExit):
        bench.main(["--sections", "flagship,nonsense", "--no-write"])
