"""Mutation testing of epsd3 with mutmut, outside the default test suite.

Run from the project root (``pip install ".[dev]"`` brings mutmut)::

    python tools/mutation.py                       # rolling kernel and integrator, all mutants
    python tools/mutation.py check --sample 60     # 60 mutants of the check's property checker
    python tools/mutation.py rolling --budget 600  # stop after 10 minutes

Each module is mutated in a throw-away copy of the committed tree (``git archive HEAD``), so
the work tree, which others may be editing, is never touched, and only that module's fast
tests run against its mutants (:data:`MODULES`; hypothesis at 10 derandomized examples per
test, tests marked ``slow`` or ``liggghts`` left out). mutmut runs under ``nice -n 10``. The
kill rate is ``killed / (killed + survived)`` over the mutants that were run; timeouts count as
killed, as mutmut counts them. ``--report FILE`` writes every survivor's diff as Markdown.
Exit status: 0, or 1 when mutmut could not run.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from mutmut.stats import status_by_exit_code

ROOT = Path(__file__).resolve().parents[1]

#: Module -> (file to mutate, the tests that run against its mutants). Chosen to be fast
#: (seconds, not minutes) and to include the kind of test that kills: transliterations,
#: golden files and LIGGGHTS reference data.
MODULES = {
    "rolling": ("src/epsd3/laws/rolling.py",
                ["tests/test_rolling_kernel.py", "tests/test_reference_pairs.py"]),
    "integrate": ("src/epsd3/dem/integrate.py", ["tests/test_mutants.py"]),
    "check": ("src/epsd3/analysis/check/properties.py", ["tests/test_check.py"]),
}

#: mutmut's verdicts (``mutmut.stats.status_by_exit_code``) that count as a kill.
KILLS = {"killed", "timeout", "segfault", "caught by type check"}

_PROFILE = '''

# added by tools/mutation.py in its throw-away copy: fewer examples per mutant
settings.register_profile("mutation", parent=settings.get_profile("ci"), max_examples=10)
settings.load_profile("mutation")
'''


@dataclass(frozen=True)
class Outcome:
    """What happened to the mutants of one module."""

    module: str
    total: int
    killed: list[str]
    timeouts: list[str]
    survived: list[str]
    no_tests: list[str]
    seconds: float

    @property
    def run(self) -> int:
        """Mutants whose tests ran to a verdict."""
        return len(self.killed) + len(self.survived)

    @property
    def kill_rate(self) -> float:
        """Killed fraction of the mutants that were run (nan when none was)."""
        return len(self.killed) / self.run if self.run else float("nan")


def _copy_tree(dest: Path, target: str, tests: list[str]) -> None:
    """The committed tree in ``dest`` with a mutmut section for ``target`` only."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", "HEAD"], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    pyproject = dest / "pyproject.toml"
    text = pyproject.read_text()
    if "[tool.mutmut]" in text:  # the repository's default section, replaced
        head, _, rest = text.partition("[tool.mutmut]")
        nxt = rest.find("\n[")
        text = head + (rest[nxt + 1:] if nxt >= 0 else "")
    text += ("\n[tool.mutmut]\nsource_paths = [\"src\"]\n"
             f"only_mutate = [{json.dumps(target)}]\n"
             f"pytest_add_cli_args_test_selection = {json.dumps(tests)}\n"
             "pytest_add_cli_args = [\"-n\", \"0\", \"-p\", \"no:cacheprovider\", \"-q\", "
             "\"-m\", "
             "\"not slow and not liggghts\"]\n")
    pyproject.write_text(text)
    with (dest / "tests" / "conftest.py").open("a") as f:
        f.write(_PROFILE)


def _mutmut(work: Path, names: list[str], deadline: float) -> bool:
    """Run ``mutmut run [names]`` in ``work`` until done or ``deadline``; False if cut."""
    env = dict(os.environ, CI="true", PYTHONPATH="")
    cmd = ["nice", "-n", "10", sys.executable, "-m", "mutmut", "run", "--max-children", "2",
           *names]
    with (work / "mutmut.log").open("ab") as log:
        proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            proc.wait(timeout=max(1.0, deadline - time.monotonic()))
            return True
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGTERM)  # our own child's process group only
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            return False


def _verdicts(work: Path, target: str) -> dict[str, str]:
    """Mutant name -> mutmut's verdict ("killed", "survived", "not checked", ...)."""
    meta = work / "mutants" / f"{target}.meta"
    if not meta.exists():
        return {}
    codes = json.loads(meta.read_text())["exit_code_by_key"]
    return {name: status_by_exit_code[code] for name, code in codes.items()}


def run_module(module: str, *, sample: int | None, seed: int, budget: float,
               report: list[str], tests: list[str] | None = None,
               mutants: list[str] | None = None) -> Outcome:
    """Mutate one module of :data:`MODULES` within ``budget`` seconds of wall time.

    ``tests`` replaces the module's test selection; ``mutants`` (names or fnmatch patterns
    as mutmut prints them) runs only those instead of all or a ``sample``.
    """
    target, default_tests = MODULES[module]
    tests = tests or default_tests
    start = time.monotonic()
    deadline = start + budget
    with tempfile.TemporaryDirectory(prefix=f"epsd3-mutation-{module}-") as tmp:
        work = Path(tmp)
        _copy_tree(work, target, tests)
        names: list[str] = list(mutants or [])
        if sample is not None and not names:
            # generation and the test-to-function map first: a filter that matches nothing
            _mutmut(work, ["no.such.mutant"], deadline)
            every = sorted(_verdicts(work, target))
            if not every:
                raise RuntimeError(f"mutmut generated no mutants; see {work}/mutmut.log")
            names = sorted(random.Random(seed).sample(every, min(sample, len(every))))
        finished = _mutmut(work, names, deadline)
        verdict = _verdicts(work, target)
        if not verdict:
            log = (work / "mutmut.log").read_text(errors="replace")[-3000:]
            raise RuntimeError(f"mutmut did not run on {target}:\n{log}")
        chosen = [n for n in sorted(verdict)
                  if not names or any(fnmatch.fnmatchcase(n, pat) for pat in names)]
        outcome = Outcome(
            module, len(verdict),
            killed=[n for n in chosen if verdict[n] in KILLS],
            timeouts=[n for n in chosen if verdict[n] == "timeout"],
            survived=[n for n in chosen if verdict[n] == "survived"],
            no_tests=[n for n in chosen if verdict[n] == "no tests"],
            seconds=time.monotonic() - start)
        if not finished:
            print(f"{module}: time budget reached, {outcome.run} of {len(chosen)} mutants run")
        for name in outcome.survived:
            diff = subprocess.run([sys.executable, "-m", "mutmut", "show", name], cwd=work,
                                  capture_output=True, text=True,
                                  env=dict(os.environ, PYTHONPATH="")).stdout
            report.append(f"### `{name}`\n\n```diff\n{diff.strip()}\n```\n")
    return outcome


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("modules", nargs="*", metavar="MODULE",
                        help=f"modules to mutate, of {', '.join(MODULES)} "
                             "(default: rolling integrate)")
    parser.add_argument("--sample", type=int, help="run this many mutants drawn at random")
    parser.add_argument("--seed", type=int, default=16, help="seed of --sample (default 16)")
    parser.add_argument("--budget", type=float, default=1500.0,
                        help="wall-time budget in s for all modules (default 1500)")
    parser.add_argument("--report", type=Path, help="write the survivors' diffs here (Markdown)")
    parser.add_argument("--tests", nargs="+", help="test files replacing the module's selection")
    parser.add_argument("--mutants", nargs="+", help="run only these mutants (names, patterns)")
    args = parser.parse_args(argv)
    modules = args.modules or ["rolling", "integrate"]
    unknown = sorted(set(modules) - set(MODULES))
    if unknown:
        parser.error(f"unknown module {unknown[0]!r}: choose from {', '.join(MODULES)}")
    start, report, outcomes = time.monotonic(), [], []
    for k, module in enumerate(modules):
        share = (args.budget - (time.monotonic() - start)) / (len(modules) - k)
        try:
            outcomes.append(run_module(module, sample=args.sample, seed=args.seed,
                                       budget=share, report=report, tests=args.tests,
                                       mutants=args.mutants))
        except (RuntimeError, subprocess.CalledProcessError) as exc:
            print(f"{module}: {exc}", file=sys.stderr)
            return 1
    print(f"{'module':<10} {'mutants':>7} {'run':>5} {'killed':>6} {'(timeout)':>9} "
          f"{'survived':>8} {'no tests':>8} {'kill rate':>9} {'time':>7}")
    for o in outcomes:
        print(f"{o.module:<10} {o.total:>7} {o.run:>5} {len(o.killed):>6} {len(o.timeouts):>9} "
              f"{len(o.survived):>8} {len(o.no_tests):>8} {o.kill_rate:>9.1%} "
              f"{o.seconds:>6.0f}s")
    for o in outcomes:
        for name in o.survived:
            print(f"survived: {name}")
        for name in o.no_tests:
            print(f"no test reaches: {name}")
    if args.report is not None:
        args.report.write_text("\n".join(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
