"""Peak pressures of the spherical underwater explosion against Cole's similitude for TNT.

    python examples/cole_comparison.py RUN.nc [RUN.nc ...] [--figure FILE.png] [--table FILE.md]
    python examples/cole_comparison.py --run [--refine 1 2] [--figure ...] [--table ...]

RUN.nc are run files of examples/underwater_explosion_spherical.toml (or of a deck like it:
a spherical charge as its first layer, water probes). The charge mass W and energy are
read from the run file's deck: W = (4 pi / 3) a^3 rho0 for the charge layer [0, a] at
density rho0, E = W e with e = p0 / ((gamma - 1) rho0). For every probe in the water the
peak of its pressure history is compared with

    P_max = 52.4 (W^(1/3) / R)^1.13 MPa    (Cole 1948, Underwater Explosions; TNT)

and the time constant (the time from the peak to p_max / e above the ambient) with
theta = 0.084 W^(1/3) (W^(1/3) / R)^(-0.23) ms, at R the probe's initial radius. With --run
the deck is run here at each --refine (cell counts times K), the run files written to
out/. The table is printed (markdown) and written with --table; --figure draws the peaks
against R / W^(1/3) on log-log axes with Cole's line. --gamma G (with --run) replaces
the products' gamma, keeping the charge's energy (p0 = (G - 1) rho0 e).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from emuscl.deck import load_deck, parse_deck
from emuscl.simulation import Simulation

DECK = Path(__file__).resolve().parent / "underwater_explosion_spherical.toml"
COLE_P_COEFFICIENT = 52.4e6      # Pa
COLE_P_EXPONENT = 1.13
COLE_THETA_COEFFICIENT = 0.084e-3  # s kg^(-1/3)
COLE_THETA_EXPONENT = -0.23
COLE_RANGE = (1.0, 5.0)           # m kg^(-1/3), the range compared here
SCALED_RANGE_TICKS = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0)
PRESSURE_TICKS_MPA = (5.0, 10.0, 20.0, 30.0, 50.0)
ARRIVAL_FACTOR = 2.0              # a probe whose peak is below this x ambient is not reached
AMBIENT_PROBE_SAMPLES = 1         # the first sample of a history is the ambient pressure


def cole_peak(scaled_range):
    """Cole's peak pressure (Pa) at R / W^(1/3) = scaled_range (m kg^(-1/3))."""
    return COLE_P_COEFFICIENT * np.asarray(scaled_range, dtype=float) ** -COLE_P_EXPONENT


def cole_theta(scaled_range, charge_mass):
    """Cole's time constant (s) at R / W^(1/3) = scaled_range for W = charge_mass (kg)."""
    return (COLE_THETA_COEFFICIENT * charge_mass ** (1.0 / 3.0)
            * np.asarray(scaled_range, dtype=float) ** -COLE_THETA_EXPONENT)


@dataclass(frozen=True)
class Charge:
    """The charge of a run: mass (kg), specific energy (J/kg), radius (m), gamma."""

    mass: float
    energy: float
    radius: float
    gamma: float


@dataclass(frozen=True)
class Peak:
    """One probe's peak: name, initial radius (m), peak (Pa), its time (s), theta (s)."""

    name: str
    radius: float
    p_max: float
    t_peak: float
    theta: float


def charge_of(problem) -> Charge:
    """The charge (the first layer: a gas sphere [0, a] at rest) of a resolved deck."""
    layer = problem.layers[0]
    x0, a = layer.x
    if x0 != 0.0 or layer.state is None:
        raise ValueError("the charge must be the first layer, x = [0, a], with a state")
    gamma = problem.materials[layer.material].gamma
    rho0, p0 = layer.state.rho, layer.state.p
    mass = 4.0 / 3.0 * math.pi * a ** 3 * rho0
    return Charge(mass=mass, energy=p0 / ((gamma - 1.0) * rho0), radius=a, gamma=gamma)


def probe_peaks(ds, problem) -> list[Peak]:
    """The peak pressure of every probe placed at a radius (`at = { x = R }`) in the water
    that the shock has reached."""
    t = ds.t_step.values
    charge_radius = problem.layers[0].x[1]
    peaks = []
    for probe in problem.probes:
        if probe.x is None or probe.x <= charge_radius:
            continue
        x = ds[f"probe_{probe.name}_x"].values
        p = ds[f"probe_{probe.name}_p"].values
        ambient = p[:AMBIENT_PROBE_SAMPLES].mean()
        i = int(np.argmax(p))
        if p[i] < ARRIVAL_FACTOR * ambient:
            continue  # the shock has not reached this probe by the run's end
        target = ambient + (p[i] - ambient) / math.e
        after = np.nonzero(p[i:] <= target)[0]
        theta = t[i + after[0]] - t[i] if after.size else math.nan
        peaks.append(Peak(probe.name, float(x[0]), float(p[i]), float(t[i]), float(theta)))
    return peaks


def read_run(path):
    """(problem, charge, peaks, (charge cells, water cells)) of a run file."""
    with xr.open_dataset(path) as ds:
        problem = parse_deck(ds.attrs["deck"], str(path), str(DECK.parent))
        # the run's own values: the deck text keeps overrides (--gamma, --refine) as comments
        cells = np.bincount(ds.layer.values)
        gamma = json.loads(ds.attrs["materials"])[problem.layers[0].material]["gamma"]
        rho0, p0 = float(ds.rho.values[0, 0]), float(ds.p.values[0, 0])
        a = problem.layers[0].x[1]
        charge = Charge(mass=4.0 / 3.0 * math.pi * a ** 3 * rho0,
                        energy=p0 / ((gamma - 1.0) * rho0), radius=a, gamma=gamma)
        return problem, charge, probe_peaks(ds.load(), problem), tuple(cells[:2])


def table(runs) -> str:
    """The markdown table of the peaks of every run beside Cole's."""
    lines = ["| R/W^(1/3) (m kg^-1/3) | R (m) | gamma | cells (charge + water) "
             "| emuscl peak (MPa) | Cole (MPa) | deviation | emuscl theta (ms) "
             "| Cole theta (ms) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, charge, peaks, (charge_cells, water_cells) in runs:
        cells = f"{charge_cells} + {water_cells}"
        w3 = charge.mass ** (1.0 / 3.0)
        for peak in peaks:
            z = peak.radius / w3
            cole = float(cole_peak(z))
            lines.append(
                f"| {z:.2f} | {peak.radius:.3f} | {charge.gamma:g} | {cells} "
                f"| {peak.p_max / 1e6:.1f} "
                f"| {cole / 1e6:.1f} | {100.0 * (peak.p_max / cole - 1.0):+.1f} % "
                f"| {peak.theta * 1e3:.3f} | {float(cole_theta(z, charge.mass)) * 1e3:.3f} |")
    return "\n".join(lines)


def figure(runs, path):
    """Peak pressure against R / W^(1/3), log-log: every run's probes and Cole's line."""
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    z = np.geomspace(COLE_RANGE[0] * 0.9, COLE_RANGE[1] * 1.1, 50)
    ax.loglog(z, cole_peak(z) / 1e6, "k-", label="Cole: 52.4 (W^(1/3)/R)^1.13 MPa")
    for (_, charge, peaks, (_, water_cells)), marker in zip(runs, "os^dv"):
        w3 = charge.mass ** (1.0 / 3.0)
        ax.loglog([p.radius / w3 for p in peaks], [p.p_max / 1e6 for p in peaks], marker,
                  mfc="none", label=f"emuscl, gamma = {charge.gamma:g}, "
                  f"{water_cells} water cells")
    ax.set_xticks(SCALED_RANGE_TICKS)
    ax.set_yticks(PRESSURE_TICKS_MPA)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("R / W^(1/3) (m kg^(-1/3))")
    ax.set_ylabel("peak pressure (MPa)")
    ax.set_title(f"W = {runs[0][1].mass:.3f} kg TNT, spherical")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def histories(path, out):
    """The pressure histories of a run's water probes, with Cole's p_max exp(-t/theta)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _, charge, peaks, (_, water_cells) = read_run(path)
    w3 = charge.mass ** (1.0 / 3.0)
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    with xr.open_dataset(path) as ds:
        t = ds.t_step.values
        for peak in peaks:
            line, = ax.plot(t * 1e3, ds[f"probe_{peak.name}_p"].values / 1e6,
                            label=f"R = {peak.radius:.2f} m")
            z = peak.radius / w3
            tail = np.linspace(0.0, 3.0 * float(cole_theta(z, charge.mass)), 40)
            ax.plot((peak.t_peak + tail) * 1e3, float(cole_peak(z)) / 1e6
                    * np.exp(-tail / cole_theta(z, charge.mass)), "--", color=line.get_color())
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("p (MPa)")
    ax.set_title(f"{water_cells} water cells; dashed: Cole's P_max exp(-t/theta)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def run_deck(refine: int, out_dir: Path, gamma: float | None = None) -> Path:
    """Run the example deck with every cell count times refine; the run file's path.

    gamma replaces the products' ratio of specific heats, the charge's pressure then set to
    (gamma - 1) rho0 e so that it holds the same energy W e.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    overrides = {"refine": refine} if refine != 1 else {}
    name = f"underwater_explosion_spherical_x{refine}"
    if gamma is not None:
        problem = load_deck(DECK)
        layer = problem.layers[0]
        overrides[f"materials.{layer.material}.gamma"] = gamma
        overrides["layers[0].state.p"] = (gamma - 1.0) * layer.state.rho * charge_of(
            problem).energy
        name += f"_gamma{gamma:g}"
    output = out_dir / f"{name}.nc"
    sim = Simulation(load_deck(DECK, overrides or None))
    start = time.perf_counter()
    sim.run(output, progress=False, dataset=False)
    print(f"{output}: {sim.steps} steps, {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return output


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="*", type=Path, help="run files")
    parser.add_argument("--run", action="store_true", help="run the example deck first")
    parser.add_argument("--refine", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--gamma", type=float, help="with --run: the products' gamma "
                        "(the charge's energy kept)")
    parser.add_argument("--out", type=Path, default=Path("out"), help="where --run writes")
    parser.add_argument("--figure", type=Path, help="write the log-log figure here")
    parser.add_argument("--histories", type=Path,
                        help="write the first run's probe pressure histories here")
    parser.add_argument("--table", type=Path, help="write the markdown table here")
    args = parser.parse_args(argv)
    paths = list(args.runs)
    if args.run:
        paths += [run_deck(k, args.out, args.gamma) for k in args.refine]
    if not paths:
        parser.error("give run files or --run")
    runs = [read_run(path) for path in paths]
    charge = runs[0][1]
    print(f"charge: W = {charge.mass:.4f} kg, a = {charge.radius:.6f} m, e = "
          f"{charge.energy / 1e6:.4f} MJ/kg, W e = {charge.mass * charge.energy / 1e6:.4f} MJ, "
          f"gamma = {charge.gamma}")
    text = table(runs)
    print(text)
    if args.table:
        args.table.write_text(text + "\n", encoding="utf-8")
    if args.figure:
        figure(runs, args.figure)
    if args.histories:
        histories(paths[0], args.histories)
    return 0


if __name__ == "__main__":
    sys.exit(main())
