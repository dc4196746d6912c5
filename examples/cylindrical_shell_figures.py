"""Figures of examples/cylindrical_shell.toml: the outer face against Lame's elastic shell.

    python examples/cylindrical_shell_figures.py RUN.nc -o FIGURE.png

Three panels from the run file's probes: the outer face's radial displacement beside the
static elastic (Lame, plane strain) displacement under the bore pressure p and twice it
(a suddenly applied load on an undamped elastic ring), the outer face's velocity, and
the pressures at the bore and on the axis. The static displacement of a thick cylinder
a < r < b under an internal pressure p, plane strain (Timoshenko & Goodier, Theory of
Elasticity, Section 28):

    u(b) = 2 (1 - nu^2) p a^2 b / (E (b^2 - a^2))

with E and nu from the steel's bulk modulus K (the Murnaghan stiffness m at the ambient
density, (2.3b)) and its shear modulus G.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import xarray as xr

from emuscl.deck import parse_deck

DECK = Path(__file__).resolve().parent / "cylindrical_shell.toml"


def lame_outer_displacement(p, a, b, K, G):
    """The static outer-face displacement (m) of a plane-strain tube a < r < b under p."""
    E = 9.0 * K * G / (3.0 * K + G)
    nu = (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G))
    return 2.0 * (1.0 - nu * nu) * p * a * a * b / (E * (b * b - a * a))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("-o", "--output", type=Path, required=True)
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with xr.open_dataset(args.run) as ds:
        problem = parse_deck(ds.attrs["deck"], str(args.run), str(DECK.parent))
        steel = problem.materials[problem.layers[1].material]
        a, b = problem.layers[1].x
        p_gas = problem.layers[0].state.p
        static = lame_outer_displacement(p_gas, a, b, steel.m, steel.G)
        t = ds.t_step.values * 1e6
        fig, axes = plt.subplots(3, 1, figsize=(7.0, 7.5), sharex=True)
        axes[0].plot(t, (ds.probe_outer_x.values - b) * 1e6, label="emuscl, outer face")
        for factor, style in ((1.0, "--"), (2.0, ":")):
            axes[0].axhline(factor * static * 1e6, color="k", ls=style,
                            label=f"{factor:g} x Lame static, {factor * static * 1e6:.0f} um")
        axes[0].set_ylabel("displacement (um)")
        axes[0].legend(loc="lower right", fontsize=8)
        axes[1].plot(t, ds.probe_outer_u.values)
        axes[1].set_ylabel("outer face u (m/s)")
        axes[2].plot(t, ds.probe_bore_p.values / 1e6, label="bore (gas | steel)")
        axes[2].plot(t, ds.probe_axis_p.values / 1e6, label="axis")
        axes[2].set_ylabel("p (MPa)")
        axes[2].set_xlabel("t (us)")
        axes[2].legend(fontsize=8)
        for ax in axes:
            ax.grid(True, alpha=0.3)
        axes[0].set_title(f"steel tube {a * 1e3:g}-{b * 1e3:g} mm, gas at "
                          f"{p_gas / 1e6:g} MPa, cylindrical")
        fig.tight_layout()
        fig.savefig(args.output, dpi=110)
        plt.close(fig)
    print(f"{args.output}: Lame static outer displacement {static * 1e6:.1f} um")
    return 0


if __name__ == "__main__":
    sys.exit(main())
