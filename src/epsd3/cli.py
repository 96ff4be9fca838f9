"""The ``epsd3`` console command (also ``python -m epsd3``).

Subcommands
-----------
``epsd3 demo``
    The epsd3 moment-rotation loop under cyclic rolling, against its exact
    dissipation; writes a plot when matplotlib is installed.
``epsd3 check FILE``
    Reads a LIGGGHTS input script and reports the rolling-friction property
    tables per type pair, derived constants and every problem LIGGGHTS would
    stop on; exit status 1 when LIGGGHTS would refuse the script.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from epsd3 import __version__
from epsd3.errors import Epsd3Error, InputError

if TYPE_CHECKING:
    from epsd3.hysteresis import HysteresisLoop

__all__ = ["main"]

#: The contact of ``epsd3 demo``: a 20 mm sphere pressed with 1 N.
DEMO_KN, DEMO_FN, DEMO_RADIUS, DEMO_PERIOD = 1e4, 1.0, 0.01, 0.01


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except BrokenPipeError:  # output piped into e.g. `head`
        return 0
    except (Epsd3Error, OSError) as err:
        print(f"epsd3: error: {err}", file=sys.stderr)
        return 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="epsd3",
        description="Reference implementation of the LIGGGHTS rolling_friction epsd3 model.",
    )
    parser.add_argument("--version", action="version", version=f"epsd3 {__version__}")
    sub = parser.add_subparsers(required=True, metavar="COMMAND")

    demo = sub.add_parser("demo", help="moment-rotation loop of epsd3 against its exact area")
    demo.add_argument("--rmu", type=float, default=0.1, help="rolling friction (default 0.1)")
    demo.add_argument("--eta-r", type=float, default=0.0,
                      help="rolling damping ratio (default 0: exact parallelogram)")
    demo.add_argument("--k-fac", type=float, default=2.25,
                      help="stiffness prefactor rollingStiffness (default 2.25)")
    demo.add_argument("--steps-per-cycle", type=int, default=2000,
                      help="time steps per rotation cycle (default 2000)")
    demo.add_argument("--plot", default="epsd3-demo.png",
                      help="PNG file for the loop plot (default epsd3-demo.png)")
    demo.add_argument("--no-plot", action="store_true", help="do not write the plot")
    demo.set_defaults(func=_demo)

    check = sub.add_parser("check", help="check the property tables of a LIGGGHTS input script")
    check.add_argument("file", help="LIGGGHTS input script")
    check.set_defaults(func=_check)
    return parser


def _demo(args: argparse.Namespace) -> int:
    from epsd3.hysteresis import dissipation_per_cycle, hysteresis_loop, stiffness_and_cap

    if not args.rmu > 0 or not args.k_fac > 0:
        raise InputError("`--rmu` and `--k-fac` must be positive for the demo")
    ratios = np.array([0.5, 1.5, 2.0, 3.0, 5.0])
    k_r, m_max = stiffness_and_cap(rmu=args.rmu, k_fac=args.k_fac, kn=DEMO_KN, fn=DEMO_FN,
                                   radius=DEMO_RADIUS)
    loop = hysteresis_loop(ratios * (m_max / k_r), rmu=args.rmu, eta_r=args.eta_r,
                           k_fac=args.k_fac, kn=DEMO_KN, fn=DEMO_FN, radius=DEMO_RADIUS,
                           period=DEMO_PERIOD, steps_per_cycle=args.steps_per_cycle)
    exact = dissipation_per_cycle(loop.amplitude, loop.k_r, loop.m_max)
    dt = loop.t[1] - loop.t[0]
    print("epsd3 demo: one rolling contact per amplitude, theta(t) = theta0 sin(2 pi t / T)")
    print(f"  kn = {DEMO_KN:g} N/m, Fn = {DEMO_FN:g} N, R = {DEMO_RADIUS:g} m, rmu = {args.rmu:g},"
          f" eta_r = {args.eta_r:g}, rollingStiffness = {args.k_fac:g}, T = {DEMO_PERIOD:g} s,"
          f" dt = {dt:.3g} s")
    print(f"  k_r = {loop.k_r:.6g} N m/rad, M_max = {loop.m_max:.6g} N m, "
          f"theta_y = M_max/k_r = {loop.theta_y:.6g} rad")
    print()
    print("  theta0/theta_y   max|M|/M_max   E per cycle [J]   exact 4 M_max (theta0-theta_y)"
          "   E/exact")
    for k, r in enumerate(ratios):
        peak = np.abs(loop.torque[:, k]).max() / loop.m_max
        ratio = f"{loop.dissipated[k] / exact[k]:.6f}" if exact[k] > 0 else "   (elastic)"
        print(f"  {r:14.2f}   {peak:12.6f}   {loop.dissipated[k]:15.6e}   {exact[k]:30.6e}"
              f"   {ratio}")
    print()
    print("  The explicit incremental spring adds a numerical dissipation of order dt")
    print("  (k_r/2 per squared rotation increment): halve dt and E/exact - 1 halves.")
    if args.eta_r != 0:
        print("  With eta_r > 0 the dashpot adds viscous dissipation below the cap.")
    if not args.no_plot:
        _plot_loop(loop, args.plot)
    return 0


def _plot_loop(loop: HysteresisLoop, path: str) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("  (no plot: install matplotlib, e.g. pip install 'epsd3[plot]')")
        return
    fig, ax = plt.subplots(figsize=(6, 4.5))
    last = slice(loop.t.size // 2, loop.t.size)
    for k in range(loop.amplitude.size):
        ax.plot(loop.theta[last, k] / loop.theta_y, loop.torque[last, k] / loop.m_max,
                label=f"theta0 = {loop.amplitude[k] / loop.theta_y:g} theta_y")
    ax.set_xlabel("relative rotation theta / theta_y")
    ax.set_ylabel("rolling torque M / M_max")
    ax.set_title("epsd3: elastic-perfectly plastic rolling resistance")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"  plot written to {path}")


def _check(args: argparse.Namespace) -> int:
    from epsd3.check import check_script

    report = check_script(args.file)
    print(report.render(), end="")
    return 1 if report.refused else 0
