"""The ``epsd3`` console command (also ``python -m epsd3``).

Subcommands
-----------
``epsd3 demo [roll]``
    A sphere rolling on a plane with rolling friction: its stopping distance and
    deceleration beside the analytic ``0.7 v0^2/(rmu g)`` and ``(5/7) rmu g``;
    writes a plot of v(t) and omega(t) R when matplotlib is installed.
``epsd3 demo loop``
    The epsd3 moment-rotation loop under cyclic rolling, against its exact
    dissipation; writes a plot when matplotlib is installed.
``epsd3 run SCRIPT [-var NAME VALUE ...]``
    Executes a LIGGGHTS input script (the subset of commands epsd3 supports) in its
    folder, writing the dump files it asks for as LIGGGHTS would; ``-var`` sets
    index-style variables as ``liggghts -var`` does.
``epsd3 run SCRIPT --sweep POINTS.csv [--jobs N] [--out TABLE.csv] [--observe NAMES] [--verbose]``
    One run per row of POINTS.csv (a header of variable names), with the row's values as
    ``-var``; the table of each row's final thermo values and observables
    (:func:`epsd3.analysis.sweep.sweep`; rows stepped as ensembles where the deck allows,
    ``--verbose`` says which and why not); a failed row is reported with its line.
``epsd3 check FILE``
    Reads a LIGGGHTS input script and reports the rolling-friction property
    tables per type pair, derived constants and every problem LIGGGHTS would
    stop on; exit status 1 when LIGGGHTS would refuse the script. Also the
    time-step advice for its scene (:mod:`epsd3.dem.stability`).
``epsd3 compare SCRIPT [--reference DIR] [--tolerance T] [--statistics NAMES] [-np N] [--keep DIR]``
    Runs a script with epsd3 in a scratch copy of its folder and compares its dump custom
    and dump local files with LIGGGHTS' (run live, or in DIR):
    :mod:`epsd3.analysis.script_compare`; exit status 1 when they part.
``epsd3 tradeoff SCRIPT``
    Runs a script at a ladder of time steps (and rollingStiffness values, rolling
    on/off, float64/float32) and prints error against cost as a Markdown table
    (:mod:`epsd3.analysis.tradeoff`); ``--csv``, ``--json``, ``--plot``.
"""

from __future__ import annotations

import argparse
import inspect
import io
import math
import os
import sys
import traceback
import warnings
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from epsd3 import __version__
from epsd3.errors import (
    Epsd3Error,
    InputError,
    LiggghtsCompatibilityWarning,
    ScriptFileError,
    TimestepWarning,
)
from epsd3.progress import ProgressBar, clear_before_output, clear_line

if TYPE_CHECKING:
    from epsd3.analysis.hysteresis import HysteresisLoop
    from epsd3.dem.simulation import Trajectory

__all__ = [
    "EXIT_ACCEPT",
    "EXIT_CANNOT_TELL",
    "EXIT_FILE",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_REFUSE",
    "EXIT_STATUSES",
    "main",
]

#: Success; ``epsd3 check``: LIGGGHTS 3.8.0 would accept the script.
EXIT_ACCEPT = 0
#: ``epsd3 check``: LIGGGHTS would refuse the script; ``run``, ``tradeoff``, ``demo``: the
#: script or the run failed (a named error, with file:line for a script).
EXIT_REFUSE = 1
#: Usage or file error: a bad option, an unreadable or missing file, input too large.
EXIT_FILE = 2
#: ``epsd3 check``: cannot tell (the effect of some command is not followed).
EXIT_CANNOT_TELL = 3
#: Internal error: a bug in epsd3 (``--debug`` shows the traceback).
EXIT_INTERNAL = 4
#: Interrupted by Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130
#: Every status :func:`main` returns.
EXIT_STATUSES = frozenset({EXIT_ACCEPT, EXIT_REFUSE, EXIT_FILE, EXIT_CANNOT_TELL,
                           EXIT_INTERNAL, EXIT_INTERRUPTED})

_EPILOG = f"""\
exit status:
  {EXIT_ACCEPT}    success; check: LIGGGHTS 3.8.0 would accept the script
  {EXIT_REFUSE}    check: LIGGGHTS would refuse it; run, liggghts, tradeoff, demo: the script or
       the run failed (a named error, with file:line for a script)
  {EXIT_FILE}    usage or file error (bad option, unreadable or missing file, input too large)
  {EXIT_CANNOT_TELL}    check: cannot tell (the effect of some command is not followed)
  {EXIT_INTERNAL}    internal error: a bug in epsd3 (--debug shows the traceback; please report it)
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C)
"""

#: The contact of ``epsd3 demo``: a 20 mm sphere pressed with 1 N.
DEMO_KN, DEMO_FN, DEMO_RADIUS, DEMO_PERIOD = 1e4, 1.0, 0.01, 0.01
#: Time steps of ``epsd3 tradeoff`` when neither ``--dt`` nor ``--ladder`` is given.
DEFAULT_LADDER = 6


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (see :data:`EXIT_STATUSES`).

    Nothing escapes as an exception: every failure is one line ``epsd3: ...`` on standard
    error and its exit status (the ``exit status`` section of ``epsd3 --help``); the
    traceback of an internal error is shown only with ``--debug``.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    for stream in (sys.stdout, sys.stderr):  # a script's bytes echoed on an ASCII terminal
        if isinstance(stream, io.TextIOWrapper):
            stream.reconfigure(errors="backslashreplace")
    try:
        with warnings.catch_warnings(), clear_before_output():
            warnings.showwarning = _show_warning
            for category in (TimestepWarning, LiggghtsCompatibilityWarning):  # part of the
                warnings.simplefilter("default", category)  # output, even under -W error
            try:
                args = _parser().parse_args(argv)
            except SystemExit as stop:  # --help, --version, or a usage error (printed)
                return EXIT_ACCEPT if stop.code is None else (
                    stop.code if isinstance(stop.code, int) else EXIT_FILE)
            return int(args.func(args))
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        _silence_stdout()
        return EXIT_ACCEPT
    except KeyboardInterrupt:
        _fail("interrupted")
        return EXIT_INTERRUPTED
    except MemoryError as err:
        _fail(f"error: too large: not enough memory ({str(err) or 'MemoryError'}); make the "
              "input smaller")
        return EXIT_FILE
    except InputError as err:  # an option's value (script values come as ParseError)
        _fail(f"error: {err}")
        return EXIT_FILE
    except ScriptFileError as err:  # the script given cannot be read (an include's: its line)
        _fail(f"error: {err}")
        return EXIT_FILE if err.line is None else EXIT_REFUSE
    except OSError as err:  # epsd3's own file errors included
        _fail(f"error: {_os_message(err)}")
        return EXIT_FILE
    except Epsd3Error as err:
        if isinstance(err.__cause__, BrokenPipeError):  # a script line that was printing
            _silence_stdout()
            return EXIT_ACCEPT
        _fail(f"error: {err}")
        return EXIT_REFUSE
    except Exception as err:  # the last resort: a bug in epsd3, said as one
        if debug:
            clear_line()
            traceback.print_exc()
        _fail(f"internal error: {type(err).__name__}: {_first_line(err)}. This is a bug in "
              "epsd3: please report it with the command and its input"
              + ("" if debug else " (--debug shows the traceback)"))
        return EXIT_INTERNAL


def _fail(text: str) -> None:
    """One line on standard error, on a line of its own."""
    clear_line()
    sys.stderr.write(f"epsd3: {text}\n")
    sys.stderr.flush()


def _first_line(err: BaseException) -> str:
    text = str(err).strip()
    return text.splitlines()[0] if text else "(no message)"


def _os_message(err: OSError) -> str:
    """``file: reason``, or the message when the error names no file."""
    if err.filename is None or isinstance(err, Epsd3Error):
        return str(err)
    return f"{os.fsdecode(err.filename)}: {err.strerror or err}"


def _show_warning(message: Warning | str, category: type[Warning], filename: str,
                  lineno: int, file: Any = None, line: str | None = None) -> None:
    """A warning as one line ``epsd3: warning: ...`` (no source line, no file name)."""
    _fail(f"warning: {message}")


def _silence_stdout() -> None:
    """Point standard output at the null device, so the exit flush raises nothing."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass  # not a real file (e.g. captured): nothing is flushed at exit


def _parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of an internal error (exit status 4)")
    parser = argparse.ArgumentParser(
        prog="epsd3", parents=[common], epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Reference implementation of the LIGGGHTS rolling_friction epsd3 model.",
    )
    parser.add_argument("--version", action="version", version=f"epsd3 {__version__}")
    sub = parser.add_subparsers(required=True, metavar="COMMAND")

    def add(name: str, **kwargs: Any) -> argparse.ArgumentParser:
        return sub.add_parser(name, parents=[common], epilog=_EPILOG,
                              formatter_class=argparse.RawDescriptionHelpFormatter, **kwargs)

    demo = add(
        "demo", help="a sphere rolling to rest against the analytic values (or: demo loop)",
        description="roll (default): a sphere rolling on a plane with rolling friction, its "
                    "stopping distance and deceleration beside the analytic values. loop: the "
                    "epsd3 moment-rotation loop under cyclic rolling against its exact area.")
    demo.add_argument("which", nargs="?", choices=("roll", "loop"), default="roll",
                      help="which demo (default roll)")
    demo.add_argument("--rmu", type=float, default=0.1, help="rolling friction (default 0.1)")
    demo.add_argument("--eta-r", type=float, default=None,
                      help="rolling damping ratio (default 0.3 for roll; 0 for loop: exact "
                           "parallelogram)")
    demo.add_argument("--k-fac", type=float, default=2.25,
                      help="stiffness prefactor rollingStiffness (default 2.25)")
    demo.add_argument("--v0", type=float, default=None,
                      help="roll: initial speed in m/s, rolling without slip (default 0.5)")
    demo.add_argument("--mu", type=float, default=None,
                      help="roll: sliding friction coefficient (default 0.5)")
    demo.add_argument("--dt", type=float, default=None,
                      help="roll: time step in s (default 1e-4; 1e-5 is the LIGGGHTS reference "
                           "run roll_plane_base, step for step, ten times slower)")
    demo.add_argument("--steps-per-cycle", type=int, default=None,
                      help="loop: time steps per rotation cycle (default 2000)")
    demo.add_argument("--plot", default="epsd3-demo.png",
                      help="PNG file for the plot (default epsd3-demo.png)")
    demo.add_argument("--no-plot", action="store_true", help="do not write the plot")
    demo.set_defaults(func=_demo)

    check = add("check", help="check the property tables of a LIGGGHTS input script")
    check.add_argument("file", help="LIGGGHTS input script")
    check.set_defaults(func=_check)

    run = add("run", help="run a LIGGGHTS input script (the subset epsd3 supports)",
                         description="Executes a LIGGGHTS input script in its folder and writes "
                                     "the dump files it asks for, as LIGGGHTS would.")
    run.add_argument("script", help="LIGGGHTS input script")
    run.add_argument("-var", "-v", nargs="+", action="append", default=[], dest="var",
                     metavar="WORD",
                     help="-var NAME VALUE [VALUE ...]: an index-style variable, as liggghts "
                          "-var (the script's own `variable NAME index` is then ignored)")
    run.add_argument("--sweep", default=None, metavar="POINTS.csv",
                     help="one run per row of this CSV file (a header of variable names), "
                          "each with its row's values as -var; prints the table of each row's "
                          "final thermo values and observables")
    run.add_argument("--jobs", type=_jobs, default=1, metavar="N",
                     help="--sweep: run N rows at a time, in N processes (default 1)")
    run.add_argument("--out", default=None, metavar="TABLE.csv",
                     help="--sweep: write the table here, each row as it finishes (a sweep "
                          "run again with the same file runs only the rows not in it); "
                          "TABLE.parquet writes Parquet at the end (needs pyarrow)")
    run.add_argument("--observe", default=None, metavar="NAMES",
                     help="--sweep: observables of atom 1 along x, comma-separated: "
                          "stopping_distance, stopping_time, final_position, final_velocity, "
                          "rest_oscillation")
    run.add_argument("--record-every", type=_jobs, default=1, metavar="K",
                     help="--sweep --observe: record every K-th step for the observables "
                          "(default 1)")
    run.add_argument("--verbose", action="store_true",
                     help="--sweep: say on standard error how the rows ran: each ensemble, "
                          "and the rows run one by one with the reason")
    run.add_argument("--no-progress", action="store_true",
                     help="no progress bar (it is shown only when stderr is a terminal)")
    run.add_argument("--precision", choices=("float64", "float32"), default="float64",
                     help="of the contact laws (default float64, as LIGGGHTS; float32 is "
                          "faster on large scenes and not LIGGGHTS)")
    run.set_defaults(func=_run)

    comp = add(
        "compare", help="run a script with epsd3 and compare its dumps with LIGGGHTS'",
        description="Runs a LIGGGHTS input script with epsd3 in a scratch copy of its folder "
                    "and compares every dump custom and dump local file it writes, matched by "
                    "file name, with LIGGGHTS' dumps of the same script: run live, or already "
                    "in --reference DIR (e.g. a cluster run's output). Per column: the largest "
                    "difference scaled by the column's range, the worst step and the first "
                    "step over the tolerance; a scene of many spheres (chaotic) compares the "
                    "statistics of each dumped step instead. Exit status 0 when everything "
                    "agrees, 1 when not, 2 for bad input.")
    comp.add_argument("script", help="LIGGGHTS input script")
    comp.add_argument("--reference", default=None, metavar="DIR",
                      help="folder of LIGGGHTS' dumps of the same script (the same file names, "
                           "plain or .gz); without it LIGGGHTS is run live")
    comp.add_argument("--tolerance", type=_non_negative, default=1e-9, metavar="T",
                      help="largest difference of a column, over its range (default 1e-9)")
    comp.add_argument("--statistics", default=None, metavar="NAMES",
                      help="chaotic scenes: comma-separated, of bed_height, max_z, "
                           "solid_fraction, coordination, kinetic_energy (default: the four "
                           "but max_z, those the dumps allow)")
    comp.add_argument("--statistics-tolerance", type=_non_negative, default=0.02, metavar="R",
                      help="relative tolerance of the statistics (default 0.02)")
    comp.add_argument("--trajectories", action="store_true",
                      help="compare every column also for a chaotic scene")
    comp.add_argument("--box", type=float, nargs=6, default=None,
                      metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
                      help="box of solid_fraction in m (default: the bed's bounding box)")
    comp.add_argument("-np", type=_jobs, default=1, dest="np", metavar="N",
                      help="MPI processes of the live LIGGGHTS run (mpirun -np N; default 1)")
    comp.add_argument("--liggghts", default=None, metavar="PATH",
                      help="LIGGGHTS executable of the live run (default: liggghts on PATH)")
    comp.add_argument("--keep", default=None, metavar="DIR",
                      help="keep both runs in this new or empty folder (DIR/epsd3, "
                           "DIR/liggghts) instead of a scratch folder")
    comp.add_argument("--no-progress", action="store_true",
                      help="no progress bar (it is shown only when stderr is a terminal)")
    comp.set_defaults(func=_compare)

    lig = add("liggghts", help="run a LIGGGHTS input script with the real LIGGGHTS",
              description="Runs SCRIPT with the liggghts executable in the script's folder "
                          "(under mpirun with -np N > 1), streaming its output; a LIGGGHTS "
                          "error is printed with the script line (exit status 1). --npz "
                          "saves a dump custom of the run as a Trajectory .npz.")
    lig.add_argument("script", help="LIGGGHTS input script")
    lig.add_argument("-np", type=_jobs, default=1, metavar="N",
                     help="MPI ranks: mpirun -np N (default 1: no mpirun)")
    lig.add_argument("--liggghts", default=None, metavar="PATH",
                     help="the LIGGGHTS executable (default $EPSD3_LIGGGHTS, then liggghts "
                          "on PATH)")
    lig.add_argument("--mpirun", default=None, metavar="PATH",
                     help="mpirun for -np > 1 (default mpirun on PATH)")
    lig.add_argument("-var", "-v", nargs="+", action="append", default=[], dest="var",
                     metavar="WORD", help="-var NAME VALUE [VALUE ...]: passed to liggghts")
    lig.add_argument("--npz", default=None, metavar="OUT.npz",
                     help="save the trajectory dump (see --dump) as arrays, t from the "
                          "script's timestep (epsd3.dem.simulation.Trajectory.load_npz "
                          "reads it)")
    lig.add_argument("--dump", default=None, metavar="ID",
                     help="--npz: the dump custom to save (default: the script's only one)")
    lig.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                     help="stop LIGGGHTS after this many seconds (exit status 1)")
    lig.set_defaults(func=_liggghts)

    trade = add(
        "tradeoff", help="accuracy against cost over a ladder of time steps",
        description="Runs a LIGGGHTS input script (as `epsd3 run`, writing no files) at a "
                    "ladder of time steps, optionally also at several rollingStiffness values "
                    "and with the rolling model on and off, in float64 and float32; prints per "
                    "run the fraction of the critical time step, each observable with its "
                    "error against the analytic value (a sphere rolling to rest), against the "
                    "smallest time step and (float32) against float64, the wall time and the "
                    "speed-up, as a Markdown table.")
    trade.add_argument("script", help="LIGGGHTS input script")
    trade.add_argument("--dt", type=_floats, default=None,
                       help="time steps in s, comma-separated (e.g. 1e-6,1e-5,1e-4)")
    trade.add_argument("--ladder", type=_ladder_count, default=None, metavar="N",
                       help="instead of --dt: N >= 2 time steps from --dt-min to the critical "
                            f"time step, geometrically (default {DEFAULT_LADDER})")
    trade.add_argument("--dt-min", type=float, default=None,
                       help="smallest time step of --ladder in s (default: the script's / 10)")
    trade.add_argument("--k-fac", type=_floats, default=None,
                       help="rollingStiffness values, comma-separated")
    trade.add_argument("--rolling", type=_on_off, default=None,
                       help="rolling model: on, off or on,off")
    trade.add_argument("--observe", default="stop",
                       help="observables, comma-separated: stop, position, omega, height, a dump "
                            "column (vx, omegay, ...) or thermo:KEYWORD (default stop)")
    trade.add_argument("--atom", type=int, default=None,
                       help="atom id whose stop is measured (default the smallest)")
    trade.add_argument("--precision", default="float64",
                       help="of the contact laws: float64 (default, as LIGGGHTS), float32 or "
                            "float64,float32 (each float32 run also against the float64 run "
                            "of its dt: error and speed-up)")
    trade.add_argument("--csv", default=None, help="write the table as CSV")
    trade.add_argument("--json", default=None, help="write everything as JSON")
    trade.add_argument("--plot", default=None,
                       help="write a PNG of error against wall time (needs matplotlib)")
    trade.add_argument("--no-progress", action="store_true",
                       help="no progress bar (it is shown only when stderr is a terminal)")
    trade.set_defaults(func=_tradeoff)
    return parser


def _floats(text: str) -> list[float]:
    try:
        return [float(w) for w in text.split(",") if w.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}") from None


def _jobs(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {n}")
    return n


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (value >= 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def _ladder_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 2:
        raise argparse.ArgumentTypeError(
            f"a ladder needs at least 2 time steps (its two ends), got {n}")
    return n


def _on_off(text: str) -> list[bool]:
    words = [w.strip() for w in text.split(",") if w.strip()]
    if not words or any(w not in ("on", "off") for w in words):
        raise argparse.ArgumentTypeError(f"expected on, off or on,off, got {text!r}")
    return [w == "on" for w in words]


#: Most time steps ``epsd3 demo roll`` takes (a tiny --dt or --rmu would run for days), and
#: the fewest to the analytic stop (fewer cannot resolve it).
MAX_DEMO_STEPS, MIN_DEMO_STEPS = 10**7, 100


def _ratio(value: float, reference: float) -> str:
    """``value / reference`` to 6 decimals, or ``-`` for a reference of 0."""
    return f"{value / reference:.6f}" if reference != 0 else "-"


#: Time step of ``epsd3 demo roll`` in s; everything else is a default of
#: :func:`epsd3.analysis.scenes.rolling_sphere` (read from its signature, so the two cannot drift).
ROLL_DT = 1e-4


def _rolling_sphere_defaults() -> dict:
    from epsd3.analysis import scenes

    return {k: p.default for k, p in inspect.signature(scenes.rolling_sphere).parameters.items()}


def _demo(args: argparse.Namespace) -> int:
    if not (0 < args.rmu < math.inf and 0 < args.k_fac < math.inf):
        raise InputError("`--rmu` and `--k-fac` must be positive for the demo (and finite)")
    if args.eta_r is not None and not 0 <= args.eta_r < math.inf:
        raise InputError("`--eta-r` must be >= 0 and finite")
    if args.which == "loop":
        for name in ("v0", "mu", "dt"):
            if getattr(args, name) is not None:
                raise InputError(f"`--{name}` applies to `epsd3 demo roll`, not to the loop")
        return _demo_loop(args)
    if args.steps_per_cycle is not None:
        raise InputError("`--steps-per-cycle` applies to `epsd3 demo loop`")
    return _demo_roll(args)


def _demo_roll(args: argparse.Namespace) -> int:
    from epsd3.analysis import analytic, measure, scenes
    from epsd3.dem.stability import advise

    d = _rolling_sphere_defaults()
    v0 = d["v0"] if args.v0 is None else args.v0
    mu = d["mu"] if args.mu is None else args.mu
    eta_r = d["eta_r"] if args.eta_r is None else args.eta_r
    dt = ROLL_DT if args.dt is None else args.dt
    if not (0 < v0 < math.inf and 0 < dt < math.inf and 0 <= mu < math.inf):
        raise InputError("`--v0` and `--dt` must be positive, `--mu` and `--eta-r` >= 0 (all "
                         "finite)")
    g = scenes.G
    sim = scenes.rolling_sphere(v0=v0, mu=mu, rmu=args.rmu, eta_r=eta_r,
                                rolling_stiffness=args.k_fac, dt=dt, g=g)
    advice = advise(sim)
    if dt > advice.critical_dt:  # it would blow up: say so instead of printing its numbers
        raise InputError(f"`--dt`: {advice.message()}")
    radius = d["radius"]
    overlap = radius - float(sim.particles.x[2, 0])
    a_est = analytic.deceleration_estimate(args.rmu, g)
    x_est = analytic.stopping_distance_estimate(v0, args.rmu, g)
    t_est = v0 / a_est if a_est > 0 else math.inf  # rmu below ~1e-323: a_est is 0
    max_time = 2.0 * t_est + 0.05
    if t_est < MIN_DEMO_STEPS * dt:
        raise InputError(f"`--v0`, `--dt`: the sphere would stop after {t_est:.3g} s, within "
                         f"{t_est / dt:.3g} steps, too few to measure a stop (at least "
                         f"{MIN_DEMO_STEPS}); use --dt {t_est / MIN_DEMO_STEPS:.2g} or less, or "
                         "a larger --v0")
    if max_time / dt > MAX_DEMO_STEPS:
        raise InputError(f"`--dt`, `--v0`, `--rmu`: the sphere would take up to "
                         f"{max_time / dt:.3g} steps to stop, more than the demo's "
                         f"{MAX_DEMO_STEPS:g}; use a larger --dt or --rmu, or a smaller --v0")
    print("epsd3 demo: a sphere rolling to rest on a plane "
          "(hertz, tangential history, rolling_friction epsd3)")
    print(f"  R = {radius:g} m, rho = {d['density']:g} kg/m^3, "
          f"Y = {d['youngs_modulus']:g} Pa, nu = {d['poisson_ratio']:g}, "
          f"e = {d['restitution']:g}, mu = {mu:g}, rmu = {args.rmu:g},")
    print(f"  eta_r = {eta_r:g}, rollingStiffness = {args.k_fac:g}, g = {g:g} m/s^2, "
          f"dt = {dt:g} s")
    print(f"  start: v0 = {v0:g} m/s, omega0 = v0/R = {v0 / radius:g} rad/s, at the static "
          f"overlap {overlap:.4g} m")
    steps_est = max(1, round(t_est / dt))
    bar = ProgressBar(True, 0, steps_est)  # drawn only when stderr is a terminal
    traj = scenes.run_until_stopped(
        sim, max_time=max_time, record_every=10,
        progress=lambda t: bar.update(min(round(t / dt), steps_est)))
    bar.update(steps_est, final=True)
    stop = measure.stopping(traj)
    phase = measure.mobilised_phase(sim, traj, settle=0.1 * t_est)
    if phase is None:
        phase = measure.mobilised_phase(sim, traj)
    print()
    print("                          simulated    analytic                     ratio")
    if stop is None:
        print(f"  stopping distance [m]   (still rolling after {traj.t[-1]:g} s)")
    else:
        print(f"  stopping distance [m]   {stop.distance:9.6f}   {x_est:9.6f}  0.7 v0^2/(rmu g)"
              f"   {_ratio(stop.distance, x_est)}")
        print(f"  stopping time [s]       {stop.time:9.6f}   {t_est:9.6f}  v0 / a"
              f"             {_ratio(stop.time, t_est)}")
    if phase is None:
        print("  deceleration            (the rolling torque never reached its cap)")
    else:
        print(f"  deceleration [m/s^2]    {phase.deceleration:9.6f}   {a_est:9.6f}  (5/7) rmu g"
              f"        {phase.deceleration / a_est:.6f}")
        exact = analytic.rolling_deceleration(args.rmu, radius, phase.overlap, g)
        print()
        print(f"  Deceleration (mean over {phase.t_start:.3g}-{phase.t_end:.3g} s, rolling torque "
              f"at its cap rmu R m g): the rigid-body")
        print(f"  rmu R g c_r / (0.4 R^2 + c_r^2) = {exact:.6f} m/s^2, lever arm c_r = R - "
              f"delta/2 (ratio {phase.deceleration / exact:.9f}).")
        if stop is not None and eta_r > 0:
            capped = measure.wall_contact(sim, traj).capped
            u1 = float(measure.rolling_velocity(sim, traj)[np.argmax(capped)])
            print("  Distance: while the rolling spring loads to its cap, the rolling dashpot "
                  "acts uncapped (as in")
            print(f"  LIGGGHTS) and takes the rolling speed from {v0:g} to {u1:.4f} m/s.")
    if not args.no_plot:
        _plot_roll(traj, radius, v0, a_est, args.plot)
    return 0


def _plot_roll(traj: Trajectory, radius: float, v0: float, a_est: float, path: str) -> None:
    def draw(ax: Any) -> None:
        ax.plot(traj.t, traj.v[:, 0, 0], label="v (centre)")
        ax.plot(traj.t, traj.omega[:, 1, 0] * radius, "--", label="omega R")
        t = np.array([0.0, v0 / a_est])
        ax.plot(t, v0 - a_est * t, ":", color="k", label="v0 - (5/7) rmu g t")

    _save_plot(draw, path, "time t [s]", "speed [m/s]",
               "epsd3: a sphere rolling to rest on a plane")

def _demo_loop(args: argparse.Namespace) -> int:
    from epsd3.analysis.hysteresis import dissipation_per_cycle, hysteresis_loop, stiffness_and_cap

    args.eta_r = 0.0 if args.eta_r is None else args.eta_r
    args.steps_per_cycle = 2000 if args.steps_per_cycle is None else args.steps_per_cycle
    ratios = np.array([0.5, 1.5, 2.0, 3.0, 5.0])
    k_r, m_max = stiffness_and_cap(rmu=args.rmu, k_fac=args.k_fac, kn=DEMO_KN, fn=DEMO_FN,
                                   radius=DEMO_RADIUS)
    theta_y = m_max / k_r if k_r > 0 else math.inf
    if not 0 < theta_y < math.inf:
        raise InputError(f"`--rmu`, `--k-fac`: the loop's yield rotation M_max/k_r = {m_max:g} /"
                         f" {k_r:g} is not a positive finite angle; use values nearer 1")
    loop = hysteresis_loop(ratios * theta_y, rmu=args.rmu, eta_r=args.eta_r,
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
    def draw(ax: Any) -> None:
        last = slice(loop.t.size // 2, loop.t.size)
        for k in range(loop.amplitude.size):
            ax.plot(loop.theta[last, k] / loop.theta_y, loop.torque[last, k] / loop.m_max,
                    label=f"theta0 = {loop.amplitude[k] / loop.theta_y:g} theta_y")

    _save_plot(draw, path, "relative rotation theta / theta_y", "rolling torque M / M_max",
               "epsd3: elastic-perfectly plastic rolling resistance")


def _save_plot(draw: Callable[[Any], None], path: str, xlabel: str, ylabel: str,
               title: str) -> None:
    """One PNG with matplotlib (Agg), or a hint when matplotlib is not installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("  (no plot: install matplotlib, e.g. pip install 'epsd3[plot]')")
        return
    fig, ax = plt.subplots(figsize=(6, 4.5))
    draw(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"  plot written to {path}")

def _variables(groups: list[list[str]]) -> dict[str, list[str]]:
    """The ``-var NAME VALUE ...`` options as NAME -> values."""
    variables: dict[str, list[str]] = {}
    for words in groups:
        if len(words) < 2:
            raise InputError(f"-var {words[0]}: give the variable's name and at least one value")
        if words[0] in variables:
            raise InputError(f"-var {words[0]} is given twice")
        variables[words[0]] = words[1:]
    return variables


def _run(args: argparse.Namespace) -> int:
    from epsd3.liggghts.script import outside_subset, run_script

    variables = _variables(args.var)
    if args.sweep is not None:
        return _run_sweep(args, variables)
    for name in ("out", "observe"):
        if getattr(args, name) is not None:
            raise InputError(f"`--{name.replace('_', '-')}` applies to `epsd3 run --sweep`")
    for name in ("jobs", "record_every"):
        if getattr(args, name) != 1:
            raise InputError(f"`--{name.replace('_', '-')}` applies to `epsd3 run --sweep`")
    if args.verbose:
        raise InputError("`--verbose` applies to `epsd3 run --sweep`")
    for line in outside_subset(args.script):  # said before the runs, not after them
        print(f"epsd3 run: note: {line}; the run stops there if it gets there",
              file=sys.stderr)
    run_script(args.script, progress=not args.no_progress, precision=args.precision,
               variables=variables)
    return EXIT_ACCEPT


def _liggghts(args: argparse.Namespace) -> int:
    """``epsd3 liggghts SCRIPT``: LIGGGHTS' output on standard output, its error (a
    :class:`~epsd3.errors.LiggghtsError`, exit status 1) as the one line of :func:`main`."""
    from epsd3.liggghts.dump_read import dump_trajectory
    from epsd3.liggghts.executable import run_script

    if args.dump is not None and args.npz is None:
        raise InputError("`--dump` chooses the dump of `--npz`")
    done = run_script(args.script, np=args.np, executable=args.liggghts, mpirun=args.mpirun,
                      log=sys.stdout, timeout=args.timeout, variables=_variables(args.var))
    if args.npz is not None:
        custom = [d for d, style in done.styles.items() if style == "custom"]
        dump = args.dump if args.dump is not None else (custom[0] if len(custom) == 1 else None)
        if dump not in custom:
            raise InputError(f"`--dump`: name the dump custom to save, one of "
                             f"{', '.join(custom) or '(none: the script has no dump custom)'}")
        dump_trajectory(done.dumps[dump], dt=done.timestep).save_npz(args.npz)
        print(f"epsd3: dump {dump} ({done.dumps[dump].name}) saved to {args.npz}")
    return EXIT_ACCEPT


def _run_sweep(args: argparse.Namespace, variables: dict[str, list[str]]) -> int:
    """``epsd3 run DECK --sweep POINTS.csv``: one run per row; failed rows named."""
    import csv
    from concurrent.futures import ProcessPoolExecutor

    from epsd3.analysis.sweep import sweep
    from epsd3.analysis.sweep.table import ERROR

    if args.precision != "float64":
        raise InputError("`--precision` is not for `--sweep` (its runs are float64)")
    with open(args.sweep, newline="") as src:
        lines = list(csv.reader(src))
    if len(lines) < 2 or not lines[0]:
        raise InputError(f"{args.sweep}: no points (a header of variable names, then one line "
                         "of values per run)")
    header = [w.strip() for w in lines[0]]
    for name, values in variables.items():
        if name in header:
            raise InputError(f"-var {name} is also a column of {args.sweep}")
        if len(values) != 1:
            raise InputError(f"-var {name}: one value with --sweep (each row is one run)")
    points = []
    for number, line in enumerate(lines[1:], start=2):
        if not any(w.strip() for w in line):
            continue
        if len(line) != len(header):
            raise InputError(f"{args.sweep}:{number}: {len(line)} values for the "
                             f"{len(header)} variables of the header")
        points.append((number, {**dict(zip(header, (w.strip() for w in line), strict=True)),
                                **{n: v[0] for n, v in variables.items()}}))
    out = args.out
    stream = out if out is not None and not out.endswith(".parquet") else None
    pool = ProcessPoolExecutor(args.jobs) if args.jobs > 1 else None
    try:
        table = sweep(args.script, [p for _, p in points], args.observe or (),
                      record_every=args.record_every, executor=pool, path=stream,
                      progress=not args.no_progress, errors="record", verbose=args.verbose)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    failed = 0
    for (number, point), message in zip(points, table[ERROR], strict=True):
        if message:
            failed += 1
            shown = " ".join(f"{k}={v}" for k, v in point.items())
            _fail(f"error: {args.sweep}:{number} ({shown}): {message}")
    if out is None:
        table.to_csv(sys.stdout)
    else:
        if stream is None:
            table.to_parquet(out)
        print(f"{len(points) - failed} of {len(points)} runs; table written to {out}")
    return EXIT_REFUSE if failed else EXIT_ACCEPT


def _check(args: argparse.Namespace) -> int:
    from epsd3.analysis.check import check_script

    report = check_script(args.file)
    print(report.render(), end="")
    return {"accept": EXIT_ACCEPT, "refuse": EXIT_REFUSE}.get(report.verdict, EXIT_CANNOT_TELL)


def _compare(args: argparse.Namespace) -> int:
    from epsd3.analysis.script_compare import compare_script

    names = None if args.statistics is None else [
        w.strip() for w in args.statistics.split(",") if w.strip()]
    try:
        result = compare_script(
            args.script, reference=args.reference, tolerance=args.tolerance,
            statistics=names, statistics_tolerance=args.statistics_tolerance,
            trajectories=args.trajectories, np=args.np, liggghts=args.liggghts,
            keep=args.keep, box=None if args.box is None else tuple(args.box),
            progress=not args.no_progress)
    except Epsd3Error as err:  # a script either program cannot run: no comparison (exit 2)
        if isinstance(err.__cause__, BrokenPipeError):
            raise
        _fail(f"error: {err}")
        return EXIT_FILE
    print(result.report(), end="")
    return EXIT_ACCEPT if result.passed else EXIT_REFUSE


def _tradeoff(args: argparse.Namespace) -> int:
    from epsd3.analysis.tradeoff import tradeoff

    if args.dt is not None and (args.ladder is not None or args.dt_min is not None):
        raise InputError("give either `--dt` or `--ladder`/`--dt-min`, not both")
    result = tradeoff(args.script, dts=args.dt,
                      n_ladder=None if args.dt is not None else (
                          DEFAULT_LADDER if args.ladder is None else args.ladder),
                      dt_min=args.dt_min, k_facs=args.k_fac, rolling=args.rolling,
                      observables=args.observe, atom=args.atom, progress=not args.no_progress,
                      precisions=args.precision)
    print(result.to_markdown(), end="")
    if args.csv:
        result.to_csv(args.csv)
        print(f"CSV written to {args.csv}")
    if args.json:
        result.to_json(args.json)
        print(f"JSON written to {args.json}")
    if args.plot:
        if result.plot(args.plot):
            print(f"plot written to {args.plot}")
        else:
            print("(no plot: install matplotlib, e.g. pip install 'epsd3[plot]')")
    return 0
