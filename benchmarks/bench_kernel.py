"""Speed of the ``rolling_friction epsd3`` kernel against a plain NumPy version and a C loop.

Run from the project root::

    python benchmarks/bench_kernel.py                      # m = 1e3 .. 1e6
    python benchmarks/bench_kernel.py --quick              # smoke run, a few seconds
    python benchmarks/bench_kernel.py --sizes 1e5,1e6 --repeat 7 --json bench.json

Every implementation gets the same seeded inputs and is checked against
:func:`epsd3.laws.rolling.epsd3` (1e-12 relative) before it is timed. The C
loop (``benchmarks/epsd3_loop.c``) is compiled on the fly into
``benchmarks/_build/``; without a C compiler its rows are skipped. See
``benchmarks/README.md`` for the rows and the goals.
"""

# ruff: noqa: E402  (the thread variables must be set before NumPy is imported)
from __future__ import annotations

import os

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
if __name__ == "__main__":
    for _name in THREAD_VARIABLES:
        os.environ[_name] = "1"

import argparse
import ctypes
import hashlib
import json
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from typing import NamedTuple

import numpy as np

from epsd3.laws.rolling import RollingResult, epsd3, pair_inputs

#: Stiffness prefactor (``rollingStiffness``) and time step of every run.
K_FAC = 2.25
DT = 1e-5
#: Agreement required of every implementation with the library kernel.
RTOL = 1e-12
#: Bytes moved per contact: 15 float64 inputs, 6 float64 outputs, 1 bool.
BYTES_PER_CONTACT = 15 * 8 + 6 * 8 + 1

HERE = Path(__file__).resolve().parent
C_SOURCE = HERE / "epsd3_loop.c"
BUILD_DIR = HERE / "_build"
C_FLAGS = ("-O3", "-march=native", "-fno-math-errno", "-shared", "-fPIC")

Outputs = tuple[np.ndarray, np.ndarray, np.ndarray]
Runner = Callable[[], Outputs]


# --- inputs ------------------------------------------------------------------------------------


class Inputs(NamedTuple):
    """The positional arguments of :func:`~epsd3.laws.rolling.epsd3`, in its order.

    Attributes
    ----------
    w, en, m_hist : ndarray, shape (3, m)
        Relative angular velocity (rad/s), unit normal, stored spring torque (N m).
    kn, fn, r_eff, i_r, rmu, eta_r : ndarray, shape (m,)
        Normal stiffness (N/m), signed normal force (N), rolling radius (m),
        rolling inertia (kg m^2), rolling friction and damping coefficients.
    """

    w: np.ndarray
    en: np.ndarray
    m_hist: np.ndarray
    kn: np.ndarray
    fn: np.ndarray
    r_eff: np.ndarray
    i_r: np.ndarray
    rmu: np.ndarray
    eta_r: np.ndarray

    @property
    def m(self) -> int:
        """Number of contacts."""
        return self.w.shape[1]


def _log_uniform(rng: np.random.Generator, low: float, high: float, m: int) -> np.ndarray:
    return np.exp(rng.uniform(np.log(low), np.log(high), m))


def _unit_rows(rng: np.random.Generator, m: int) -> np.ndarray:
    v = rng.standard_normal((3, m))
    return v / np.sqrt(np.einsum("ij,ij->j", v, v))


def make_inputs(m: int, seed: int = 20110269, sliding: float = 0.4) -> Inputs:
    """Random, physically sensible contacts, the same for a given ``(m, seed)``.

    Parameters
    ----------
    m : int
        Number of contacts.
    seed : int, optional
        Seed of :func:`numpy.random.default_rng`.
    sliding : float, default 0.4
        Fraction of contacts whose stored torque already exceeds the cap
        (unloading or sliding contacts). Together with contacts that the
        increment pushes over the cap, about 40 % end at full mobilisation.

    Returns
    -------
    Inputs
        Contiguous float64 arrays: glass-like spheres (2500 kg/m^3) with radii
        2e-3..2e-2 m (so ``r_eff`` 1e-3..1e-2 m, ``i_r`` from
        :func:`~epsd3.laws.rolling.pair_inputs`), ``kn`` 1e3..1e5 N/m,
        ``|fn|`` 0.01..10 N with 10 % tensile, ``rmu`` 0..0.5, ``eta_r`` 0..1,
        ``|w|`` 0.1..30 rad/s, tangential history up to 1.1 times the cap.
    """
    rng = np.random.default_rng(seed)
    radius = _log_uniform(rng, 2e-3, 2e-2, 2 * m).reshape(2, m)
    mass = 2500.0 * 4.0 / 3.0 * np.pi * radius**3
    omega = rng.standard_normal((2, 3, m)) * _log_uniform(rng, 0.1, 30.0, m) / np.sqrt(6.0)
    geometry = pair_inputs(omega[0], omega[1], radius[0], radius[1], mass[0], mass[1])

    en = _unit_rows(rng, m)
    kn = _log_uniform(rng, 1e3, 1e5, m)
    fn = _log_uniform(rng, 0.01, 10.0, m) * np.where(rng.random(m) < 0.1, -1.0, 1.0)
    rmu = rng.uniform(0.0, 0.5, m)
    eta_r = rng.uniform(0.0, 1.0, m)

    # History: a tangential direction, magnitude a fraction of the cap |fn| R rmu.
    tangent = _unit_rows(rng, m)
    tangent -= np.einsum("ij,ij->j", tangent, en) * en
    tangent /= np.sqrt(np.einsum("ij,ij->j", tangent, tangent))
    level = np.where(rng.random(m) < sliding, rng.uniform(1.0, 1.1, m), rng.uniform(0.0, 0.95, m))
    m_hist = tangent * (level * np.abs(fn) * geometry.r_eff * rmu)

    return Inputs(
        *(np.ascontiguousarray(a, dtype=np.float64) for a in (geometry.w, en, m_hist, kn, fn)),
        *(np.ascontiguousarray(a, dtype=np.float64) for a in (geometry.r_eff, geometry.i_r)),
        rmu, eta_r,
    )


# --- the implementations -----------------------------------------------------------------------


def epsd3_numpy(
    w: np.ndarray,
    en: np.ndarray,
    m_hist: np.ndarray,
    kn: np.ndarray,
    fn: np.ndarray,
    r_eff: np.ndarray,
    i_r: np.ndarray,
    rmu: np.ndarray,
    eta_r: np.ndarray,
    k_fac: float,
    dt: float,
) -> Outputs:
    """The epsd3 torque written the way most people would write it in NumPy.

    Parameters
    ----------
    w, en, m_hist : ndarray, shape (m, 3)
        Relative angular velocity (rad/s), unit normal, stored torque (N m), one row per contact.
    kn, fn, r_eff, i_r, rmu, eta_r : ndarray, shape (m,)
        As in :func:`~epsd3.laws.rolling.epsd3`.
    k_fac, dt : float
        Stiffness prefactor and time step (s).

    Returns
    -------
    torque, m_hist, capped : ndarray, shapes (m, 3), (m, 3), (m,)
        Same meaning as :class:`~epsd3.laws.rolling.RollingResult`
        (torsion removed, history updated).
    """
    w_t = w - np.sum(w * en, axis=1)[:, np.newaxis] * en
    k_r = k_fac * kn * rmu**2 * r_eff**2
    trial = m_hist + (k_r * dt)[:, np.newaxis] * w_t
    mag = np.linalg.norm(trial, axis=1)
    m_max = np.abs(fn) * r_eff * rmu
    capped = mag > m_max
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(capped, m_max / mag, 1.0)
    spring = trial * scale[:, np.newaxis]
    c_r = eta_r * 2.0 * np.sqrt(i_r * k_r)
    torque = np.where(capped[:, np.newaxis], spring, spring + c_r[:, np.newaxis] * w_t)
    return torque, spring, capped


def _row_buffers(m: int) -> Outputs:
    return np.empty((3, m)), np.empty((3, m)), np.empty(m, dtype=bool)


def prepare_library(inputs: Inputs, *, check_finite: bool) -> Runner:
    """The library kernel with preallocated ``out=`` buffers (history not updated in place)."""
    out = RollingResult(*_row_buffers(inputs.m))

    def run() -> Outputs:
        return epsd3(*inputs, k_fac=K_FAC, dt=DT, out=out, check_finite=check_finite)

    return run


def prepare_float32(inputs: Inputs) -> Runner:
    """The library kernel in float32 (``dtype=np.float32``), on float32 copies made before."""
    single = Inputs(*(a.astype(np.float32) for a in inputs))
    out = RollingResult(np.empty((3, inputs.m), np.float32), np.empty((3, inputs.m), np.float32),
                        np.empty(inputs.m, dtype=bool))

    def run() -> Outputs:
        return epsd3(*single, k_fac=K_FAC, dt=DT, out=out, check_finite=False, dtype=np.float32)

    return run


def prepare_baseline(inputs: Inputs) -> Runner:
    """:func:`epsd3_numpy` on ``(m, 3)`` copies of the inputs; returns ``(3, m)`` views."""
    columns = [np.ascontiguousarray(a.T) for a in inputs[:3]]
    args = (*columns, *inputs[3:], K_FAC, DT)

    def run() -> Outputs:
        torque, hist, capped = epsd3_numpy(*args)
        return torque.T, hist.T, capped

    return run


class CLoopUnavailableError(RuntimeError):
    """No C compiler was found, or the C loop did not compile."""


class CLoop(NamedTuple):
    """``benchmarks/epsd3_loop.c`` compiled and loaded with :mod:`ctypes`.

    Attributes
    ----------
    library : ctypes.CDLL
        The shared object with ``epsd3_loop`` and ``stream_floor``.
    compiler : str
        First line of ``<cc> --version``.
    """

    library: ctypes.CDLL
    compiler: str

    def prepare(self, inputs: Inputs, function: str = "epsd3_loop") -> Runner:
        """A runner calling ``function`` (``epsd3_loop`` or ``stream_floor``) on ``inputs``."""
        for a in inputs:
            if a.dtype != np.float64 or not a.flags.c_contiguous:
                raise ValueError("the C loop needs C-contiguous float64 inputs")
        func = getattr(self.library, function)
        out = _row_buffers(inputs.m)
        pointers = [a.ctypes.data for a in (*inputs, *out)]
        args = (inputs.m, *pointers[:9], K_FAC, DT, *pointers[9:])

        def run() -> Outputs:
            func(*args)
            return out

        return run


def find_compiler() -> str | None:
    """The C compiler: ``$CC`` if set, else the first of cc, gcc, clang on PATH."""
    candidates = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc", "clang"]
    return next((path for c in candidates if (path := shutil.which(c))), None)


def build_c_loop(build_dir: Path = BUILD_DIR) -> CLoop:
    """Compile (once per source, compiler and flags) and load the C loop.

    Parameters
    ----------
    build_dir : Path, default ``benchmarks/_build``
        Where the shared object goes (git-ignored).

    Returns
    -------
    CLoop

    Raises
    ------
    CLoopUnavailableError
        With the reason, if there is no compiler or compilation fails.
    """
    cc = find_compiler()
    if cc is None:
        raise CLoopUnavailableError("no C compiler found (set CC or install cc/gcc/clang)")
    try:
        version = subprocess.run(
            [cc, "--version"], capture_output=True, text=True, check=True
        ).stdout.splitlines()[0]
    except (OSError, subprocess.CalledProcessError, IndexError) as exc:
        raise CLoopUnavailableError(f"{cc} --version failed: {exc}") from exc

    key = hashlib.sha256(
        "\0".join([C_SOURCE.read_text(), cc, version, *C_FLAGS, cpu_model()]).encode()
    ).hexdigest()[:16]
    build_dir.mkdir(parents=True, exist_ok=True)
    target = build_dir / f"epsd3_loop-{key}.so"
    if not target.exists():
        fd, tmp = tempfile.mkstemp(suffix=".so", dir=build_dir)
        os.close(fd)
        cmd = [cc, *C_FLAGS, "-o", tmp, str(C_SOURCE), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            os.unlink(tmp)
            raise CLoopUnavailableError(f"`{' '.join(cmd)}` failed:\n{proc.stderr.strip()}")
        os.replace(tmp, target)  # atomic: concurrent runs never load a half-written file

    library = ctypes.CDLL(str(target))
    pointer = ctypes.c_void_p
    for name in ("epsd3_loop", "stream_floor"):
        func = getattr(library, name)
        func.restype = None
        func.argtypes = [
            ctypes.c_ssize_t, *[pointer] * 9, ctypes.c_double, ctypes.c_double, *[pointer] * 3
        ]
    return CLoop(library, version)


# --- checking and timing -----------------------------------------------------------------------


def reference(inputs: Inputs) -> RollingResult:
    """The library kernel on ``inputs`` with its defaults: what every row is checked against."""
    return epsd3(*inputs, k_fac=K_FAC, dt=DT)


def torque_scale(inputs: Inputs) -> np.ndarray:
    """Per-contact magnitude bound ``|M_hist| + (k_r dt + C_r) |w|`` of every term, in N m.

    Round-off is relative to this, not to the result: with ``w`` parallel to
    the normal the exact tangential part is 0 and any rounding is "infinitely"
    wrong relative to it.
    """
    k_r = K_FAC * inputs.kn * inputs.rmu * inputs.rmu * inputs.r_eff * inputs.r_eff
    c_r = inputs.eta_r * 2.0 * np.sqrt(inputs.i_r * k_r)
    norm = partial(np.linalg.norm, axis=0)
    return norm(inputs.m_hist) + (k_r * DT + c_r) * norm(inputs.w)


def check_agrees(name: str, got: Outputs, want: Outputs, inputs: Inputs) -> float:
    """Require ``got`` to equal the library result ``want`` within :data:`RTOL`.

    Returns
    -------
    float
        The largest error relative to :func:`torque_scale` (over torque and history).

    Raises
    ------
    AssertionError
        If a mobilisation flag differs or an error exceeds ``RTOL`` (NaN included).
    """
    if not np.array_equal(got[2], want[2]):
        bad = np.flatnonzero(got[2] != want[2])
        raise AssertionError(f"{name}: `capped` differs at {bad.size} contacts, e.g. {bad[:5]}")
    scale = torque_scale(inputs)
    worst = 0.0
    for label, a, b in (("torque", got[0], want[0]), ("m_hist", got[1], want[1])):
        err = np.max(np.abs(np.asarray(a) - b), axis=0, initial=0.0)
        ok = err <= RTOL * scale
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            raise AssertionError(
                f"{name}: `{label}` off by {err[i]:.3g} N m at contact {i} (scale {scale[i]:.3g})"
            )
        with np.errstate(divide="ignore", invalid="ignore"):
            worst = max(worst, float(np.max(np.where(scale > 0, err / scale, 0.0), initial=0.0)))
    return worst


def float32_error(got: Outputs, want: Outputs, inputs: Inputs) -> tuple[float, float]:
    """(fraction of contacts whose mobilisation flag flipped, largest error of the others).

    The error is relative to :func:`torque_scale`, over torque and history. A flag
    flips where float32 rounding moves ``|M|`` across ``M_max``; there the dashpot
    switches, so those contacts differ by the dashpot torque, not by rounding.
    """
    same = got[2] == want[2]
    scale = torque_scale(inputs)[same]
    worst = 0.0
    for a, b in ((got[0], want[0]), (got[1], want[1])):
        err = np.max(np.abs(np.asarray(a, np.float64) - b), axis=0, initial=0.0)[same]
        with np.errstate(divide="ignore", invalid="ignore"):
            worst = max(worst, float(np.max(np.where(scale > 0, err / scale, 0.0), initial=0.0)))
    return float(1.0 - same.mean()), worst


class Timing(NamedTuple):
    """Best of several measurements of one implementation at one size.

    Attributes
    ----------
    calls : int
        Calls per measurement (enough for ``min_time``).
    seconds : list of float
        Wall time of each measurement.
    ns_per_contact : float
        Best measurement / (calls m), in ns.
    """

    calls: int
    seconds: list[float]
    ns_per_contact: float

    @property
    def contacts_per_s(self) -> float:
        """Throughput of the best measurement."""
        return 1e9 / self.ns_per_contact


def measure(run: Runner, m: int, min_time: float, repeat: int) -> Timing:
    """Time ``run`` with :func:`time.perf_counter`: calls per measurement so that one
    lasts at least ``min_time``, minimum of ``repeat`` measurements."""

    def clock(calls: int) -> float:
        start = time.perf_counter()
        for _ in range(calls):
            run()
        return time.perf_counter() - start

    calls = 1
    while (elapsed := clock(calls)) < min_time:
        calls = max(2 * calls, int(1.2 * calls * min_time / max(elapsed, 1e-9)))
    seconds = [elapsed, *(clock(calls) for _ in range(repeat - 1))]
    return Timing(calls, seconds, 1e9 * min(seconds) / (calls * m))


# --- the run -----------------------------------------------------------------------------------


class Row(NamedTuple):
    """One implementation: table label, runner factory, whether its results are checked.

    ``single`` rows compute in float32: they are compared, not checked (see
    :func:`float32_error`).
    """

    label: str
    prepare: Callable[[Inputs], Runner]
    checked: bool = True
    single: bool = False


LIBRARY = "epsd3 (out=, check_finite=False)"
LIBRARY_CHECKED = "epsd3 (out=, check_finite=True)"
SINGLE = "epsd3 float32 (out=, check_finite=False)"
BASELINE = "plain NumPy ((m,3), np.where)"
C_LOOP = "C loop (cc -O3 -march=native)"
FLOOR = f"memory floor (C, {BYTES_PER_CONTACT} B/contact)"


def rows(c_loop: CLoop | None) -> list[Row]:
    """The implementations of this run (the C rows only when the loop was built)."""
    table = [
        Row(LIBRARY, partial(prepare_library, check_finite=False)),
        Row(LIBRARY_CHECKED, partial(prepare_library, check_finite=True)),
        Row(SINGLE, prepare_float32, checked=False, single=True),
        Row(BASELINE, prepare_baseline),
    ]
    if c_loop is not None:
        table += [
            Row(C_LOOP, c_loop.prepare),
            Row(FLOOR, partial(c_loop.prepare, function="stream_floor"), checked=False),
        ]
    return table


def cpu_model() -> str:
    """CPU model name from /proc/cpuinfo (or :func:`platform.processor`)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine(c_loop: CLoop | None) -> dict[str, str]:
    """What the numbers depend on."""
    return {
        "cpu": cpu_model(),
        "logical_cpus": str(os.cpu_count()),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "compiler": c_loop.compiler if c_loop else "none",
        "threads": ", ".join(f"{v}={os.environ.get(v, 'unset')}" for v in THREAD_VARIABLES),
    }


def ratio(results: dict[str, dict[int, Timing]], top: str, bottom: str, m: int) -> float | None:
    """``ns(top) / ns(bottom)`` at ``m``, or None if either row is missing."""
    try:
        return results[top][m].ns_per_contact / results[bottom][m].ns_per_contact
    except KeyError:
        return None


RATIOS = (
    ("speed-up plain NumPy / epsd3", BASELINE, LIBRARY),
    ("speed-up epsd3 float64 / float32", LIBRARY, SINGLE),
    ("epsd3 / C loop", LIBRARY, C_LOOP),
    ("epsd3 / memory floor", LIBRARY, FLOOR),
)


def goals(results: dict[str, dict[int, Timing]]) -> list[tuple[str, str]]:
    """``(PASS|MISS|SKIP, text)`` for each goal of the kernel."""

    def verdict(value: float | None, ok: Callable[[float], bool], text: str) -> tuple[str, str]:
        if value is None:
            return "SKIP", f"{text}: not measured in this run"
        return ("PASS" if ok(value) else "MISS"), f"{text}: {value:.2f}"

    at_1e5 = results[LIBRARY].get(100_000)
    return [
        verdict(at_1e5 and at_1e5.ns_per_contact, lambda v: v <= 20.0,
                "m=1e5 epsd3 <= 20 ns/contact"),
        verdict(ratio(results, LIBRARY, C_LOOP, 1_000_000), lambda v: v <= 2.5,
                "m=1e6 epsd3 within 2.5x of the C loop (epsd3/C)"),
        verdict(ratio(results, BASELINE, LIBRARY, 1_000_000), lambda v: v >= 3.5,
                "m=1e6 epsd3 >= 3.5x faster than plain NumPy (plain/epsd3)"),
    ]


def _size_label(m: int) -> str:
    exponent = int(np.log10(m))
    return f"1e{exponent}" if 10**exponent == m else str(m)


def markdown(results: dict[str, dict[int, Timing]], sizes: Sequence[int]) -> str:
    """ns/contact and Mcontacts/s tables with the ratio rows."""

    def table(title: str, lines: list[tuple[str, list[str]]]) -> list[str]:
        head = f"| {title} | " + " | ".join(f"m = {_size_label(m)}" for m in sizes) + " |"
        rule = "|---|" + "---:|" * len(sizes)
        return [head, rule, *(f"| {name} | " + " | ".join(cells) + " |" for name, cells in lines)]

    def cell(value: float | None, fmt: str) -> str:
        return "-" if value is None else format(value, fmt)

    def get(label: str, m: int) -> Timing | None:
        return results[label].get(m)

    ns = [(label, [cell(t and t.ns_per_contact, ".1f") for m in sizes for t in [get(label, m)]])
          for label in results]
    ns += [(name, [cell(ratio(results, a, b, m), ".2f") + "x" for m in sizes])
           for name, a, b in RATIOS if a in results and b in results]
    rate = [(label, [cell(t and t.contacts_per_s / 1e6, ".1f") for m in sizes
                     for t in [get(label, m)]]) for label in results]
    return "\n".join([*table("ns/contact", ns), "", *table("Mcontacts/s", rate)])


def run_benchmark(sizes: Sequence[int], repeat: int, min_time: float, seed: int) -> dict:
    """Check and time every implementation at every size; print progress and the tables.

    Returns
    -------
    dict
        Machine, settings, per-row timings and goals (what ``--json`` writes).
    """
    try:
        c_loop: CLoop | None = build_c_loop()
    except CLoopUnavailableError as exc:
        c_loop = None
        print(f"C loop and memory floor skipped: {exc}")
    info = machine(c_loop)
    for key, value in info.items():
        print(f"{key:>13}: {value}")

    table = rows(c_loop)
    results: dict[str, dict[int, Timing]] = {row.label: {} for row in table}
    checks: dict[str, dict[int, float]] = {row.label: {} for row in table
                                           if row.checked or row.single}
    for m in sizes:
        inputs = make_inputs(m, seed)
        want = reference(inputs)
        print(f"\nm = {_size_label(m)}: {want.capped.mean():.0%} of contacts at full mobilisation")
        for row in table:
            run = row.prepare(inputs)
            if row.checked:
                checks[row.label][m] = check_agrees(row.label, run(), want, inputs)
            timing = measure(run, m, min_time, repeat)
            results[row.label][m] = timing
            checked = f"  (max rel. err {checks[row.label][m]:.1e})" if row.checked else ""
            if row.single:
                flipped, worst = float32_error(run(), want, inputs)
                checks[row.label][m] = worst
                checked = f"  (vs float64: {flipped:.1e} flags flipped, max rel. err {worst:.1e})"
            print(f"  {row.label:<36} {timing.ns_per_contact:9.1f} ns/contact"
                  f"  x{timing.calls} calls{checked}")
        del inputs, want

    print("\n" + markdown(results, sizes) + "\n")
    verdicts = goals(results)
    for status, text in verdicts:
        print(f"{status}  {text}")
    return {
        "machine": info,
        "settings": {"sizes": list(sizes), "repeat": repeat, "min_time_s": min_time,
                     "seed": seed, "k_fac": K_FAC, "dt": DT, "rtol": RTOL},
        "results": {label: {str(m): {**t._asdict(), "contacts_per_s": t.contacts_per_s,
                                     "max_rel_err": checks.get(label, {}).get(m)}
                            for m, t in by_size.items()}
                    for label, by_size in results.items()},
        "ratios": {name: {str(m): ratio(results, a, b, m) for m in sizes} for name, a, b in RATIOS},
        "goals": [{"status": s, "goal": g} for s, g in verdicts],
    }


def parse_sizes(text: str) -> list[int]:
    """``"1e3,1e4"`` -> ``[1000, 10000]``."""
    sizes = [int(float(s)) for s in text.split(",") if s.strip()]
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError(f"sizes must be positive integers, got {text!r}")
    return sizes


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit status (0 unless a check fails)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=parse_sizes, default=None,
                        help="comma-separated contact counts (default 1e3,1e4,1e5,1e6)")
    parser.add_argument("--repeat", type=int, default=None,
                        help="measurements per row and size, best is kept (default 5)")
    parser.add_argument("--min-time", type=float, default=None,
                        help="seconds per measurement (default 0.2)")
    parser.add_argument("--seed", type=int, default=20110269, help="input seed")
    parser.add_argument("--json", type=Path, metavar="PATH", help="also write the results here")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: m = 1e3,1e4, 2 repeats of 0.02 s")
    args = parser.parse_args(argv)
    quick = {"sizes": [1_000, 10_000], "repeat": 2, "min_time": 0.02}
    full = {"sizes": [1_000, 10_000, 100_000, 1_000_000], "repeat": 5, "min_time": 0.2}
    defaults = quick if args.quick else full
    settings = {k: v if (v := getattr(args, k)) is not None else defaults[k] for k in defaults}
    if settings["repeat"] < 1:
        parser.error("--repeat must be at least 1")

    report = run_benchmark(settings["sizes"], settings["repeat"], settings["min_time"], args.seed)
    if args.json:
        args.json.write_text(json.dumps(report, indent=2) + "\n")
        print(f"\nresults written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
