"""How fast :func:`epsd3.liggghts.dump_read.read_dump` reads a large LIGGGHTS dump.

Writes, with epsd3's own dump writer into a temporary folder, a ``dump custom`` of
``--atoms`` spheres (default the 9,513 of the settled bed) over ``--frames`` frames (default
100), twice: the comparison dump of ``id x y z vx vy vz omegax omegay omegaz fx fy fz tqx
tqy tqz radius`` with ``%.17g``, and LIGGGHTS' default ``%g`` of ``id type x y z vx vy vz
omegax omegay omegaz radius``. Then reads each with pyarrow's converter (when pyarrow is
installed) and with NumPy's, best of ``--repeat``, and prints wall and CPU seconds::

    python benchmarks/bench_dump_read.py

The numbers are reported in ``docs/liggghts.md``; tests never assert times.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from epsd3.liggghts import dump_read
from epsd3.liggghts.dump import CUSTOM_KEYWORDS, Dump

EXACT = ["id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "fx", "fy", "fz",
         "tqx", "tqy", "tqz", "radius"]
DEFAULT = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz",
           "radius"]


def write(path: Path, columns: list[str], exact: bool, atoms: int, frames: int) -> None:
    """A dump of random values (magnitudes 1e-9 to 1) at steps 0, 100, ..."""
    ints = tuple(CUSTOM_KEYWORDS[c] for c in columns)
    dump = Dump("d", "all", "custom", 100, str(path), path, tuple(columns), ints)
    if exact:
        dump.set_format(" ".join("%d" if i else "%.17g" for i in ints))
    rng = np.random.default_rng(7)
    for k in range(frames):
        values = [np.arange(1, atoms + 1) if c == "id" else np.ones(atoms) if c == "type"
                  else rng.standard_normal(atoms) * 10.0 ** rng.integers(-9, 1)
                  for c in columns]
        dump.write(100 * k, "ffffff", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), values)
    dump.close()


def cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_SELF)
    return use.ru_utime + use.ru_stime


def timed(path: Path, repeat: int) -> tuple[float, float]:
    """Best wall and CPU seconds of ``read_dump(path)``."""
    best = (np.inf, np.inf)
    for _ in range(repeat):
        c, t = cpu(), time.perf_counter()
        dump_read.read_dump(path)
        best = min(best, (time.perf_counter() - t, cpu() - c))
    return best


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--atoms", type=int, default=9513)
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    try:
        import pyarrow  # noqa: F401
        converters = ["pyarrow", "numpy"]
    except ImportError:
        converters = ["numpy"]
    arrow = dump_read._arrow_numbers
    print("| dump | MB | converter | wall s | CPU s |\n|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="epsd3-bench-dump-") as tmp:
        for name, columns, exact in (("%.17g", EXACT, True), ("%g", DEFAULT, False)):
            path = Path(tmp) / "dump.bed"
            write(path, columns, exact, args.atoms, args.frames)
            size = path.stat().st_size / 1e6
            for converter in converters:
                dump_read._arrow_numbers = arrow if converter == "pyarrow" else (
                    lambda *a: None)
                wall, used = timed(path, args.repeat)
                print(f"| {args.atoms} atoms x {args.frames} frames, {len(columns)} columns, "
                      f"{name} | {size:.0f} | {converter} | {wall:.2f} | {used:.2f} |")
            dump_read._arrow_numbers = arrow
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
