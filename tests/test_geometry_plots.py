"""Figures of runs off the planar case: no planar exact solution is drawn over them, and
a long deck title is wrapped to the figure's width instead of running off it."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

from emuscl.plot.runs import exact_overlay  # noqa: E402
from emuscl.plot.style import figure_title, plot_style  # noqa: E402


def test_no_planar_exact_overlay_on_a_spherical_run():
    ds = SimpleNamespace(attrs={"geometry": "spherical"})
    overlay = exact_overlay(ds, problem=object())
    exact, note = overlay(1e-6)
    assert exact is None and "planar" in note and "spherical" in note


def test_long_titles_are_wrapped_to_the_figure_width():
    heading = "A cylindrical steel shell around a gas under pressure released at t = 0 " * 3
    with plot_style() as plt:
        fig = plt.figure(figsize=(7.0, 5.0))
        text = figure_title(fig, heading, "t = 1 us")
        plt.close(fig)
    lines = text.split("\n")
    assert len(lines) >= 3 and lines[-1] == "t = 1 us"
    assert max(len(line) for line in lines) <= 7.0 * 11.5
    assert " ".join(lines[:-1]) == heading.strip()
