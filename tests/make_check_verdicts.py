"""Record what the real LIGGGHTS 3.8.0 says about every deck of the check corpus.

Run from the project root with ``liggghts`` on PATH::

    python tests/make_check_verdicts.py            # mutants -> tests/data/fuzz/verdicts.json
    python tests/make_check_verdicts.py --decks    # tests/data/decks -> .../decks/verdicts.json
                                                   # (grain_final.restart made first)
    python tests/make_check_verdicts.py --docs     # epsd3 check's tables -> docs/check_corpus.md

Each deck runs in a temporary folder of its own, as ``in.case`` beside the files it reads, with
``liggghts -in in.case -log none -echo none`` (60 s timeout, two at a time). Stored per deck:
the exit status, the first ``ERROR`` line (its text, and separately the ``file.cpp:line`` suffix
naming the LIGGGHTS source line), whether it timed out and the SHA-256 of the deck's bytes, so
``tests/test_check_corpus.py`` knows the stored verdict belongs to the deck it builds. A deck is
*refused* when LIGGGHTS exits non-zero, prints an ``ERROR`` line or times out.

``--docs`` needs no LIGGGHTS: it runs ``epsd3 check`` on the corpus and writes the confusion
table and the deck-pattern table between the markers of ``docs/check_corpus.md``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import fuzz_decks
from fuzz_decks import Case

ROOT = Path(__file__).parent.parent
FUZZ_VERDICTS = fuzz_decks.DATA / "fuzz" / "verdicts.json"
DECK_VERDICTS = fuzz_decks.DECKS / "verdicts.json"
DOC = ROOT / "docs" / "check_corpus.md"
TIMEOUT = 60.0  # s
JOBS = 2
#: An ERROR line, its message (it may go on over further lines) and the source suffix after it.
ERROR = re.compile(r"^ERROR(?: on proc \d+)?: (.*?)\s*(?:\((\./src/[^()\s]+:\d+)\)|\Z)",
                   re.MULTILINE | re.DOTALL)
CHECK_VERDICTS = ("accept", "refuse", "cannot tell")
#: The restart file of the read_restart decks, made by LIGGGHTS (:func:`make_restart_file`).
RESTART_FILE = "grain_final.restart"
#: Commands named per deck in the pattern table (the rest are counted).
SHOWN = 6
#: Exit status of ``epsd3 check`` for each verdict.
CLI_STATUS = {0: "accept", 1: "refuse", 3: "cannot tell"}


# ---------------------------------------------------------------------- LIGGGHTS
def liggghts_verdict(case: Case, liggghts: str) -> dict[str, object]:
    """Run LIGGGHTS on one deck; returns the record stored in the verdicts file.

    Returns
    -------
    dict
        ``sha256`` of the deck bytes, ``returncode`` (None after a timeout), ``error`` (the
        first ERROR line without its source suffix) and ``where`` (that suffix,
        ``./src/file.cpp:NNN``), ``timeout`` and ``refused``.
    """
    # An error on one rank (MPI_Abort) loses a block-buffered stdout: ask for line buffering.
    stdbuf = shutil.which("stdbuf")
    command = [*([stdbuf, "-oL"] if stdbuf else []), liggghts, "-in", "in.case", "-log", "none",
               "-echo", "none"]
    with tempfile.TemporaryDirectory() as tmp:
        fuzz_decks.write_case(case, Path(tmp))
        try:
            done = subprocess.run(command, cwd=tmp, capture_output=True, timeout=TIMEOUT)
            returncode, out = done.returncode, done.stdout + done.stderr
        except subprocess.TimeoutExpired as err:
            returncode, out = None, (err.stdout or b"") + (err.stderr or b"")
    m = ERROR.search(out.decode("utf-8", "replace"))
    return {"sha256": case.sha256, "returncode": returncode,
            "error": m.group(1) if m else None, "where": m.group(2) if m else None,
            "timeout": returncode is None,
            "refused": returncode != 0 or m is not None}


def load_verdicts(path: Path) -> dict[str, dict[str, object]]:
    """The stored LIGGGHTS records of a verdicts file, by case name."""
    return json.loads(path.read_text())["cases"]


def write_verdicts(path: Path, records: dict[str, dict[str, object]], version: str) -> None:
    """Write the records sorted by name, one case a line (small diffs when regenerated)."""
    rows = [f"  {json.dumps(name)}: {json.dumps(records[name], sort_keys=True)}"
            for name in sorted(records)]
    head = {"liggghts": version, "command": "liggghts -in in.case -log none -echo none",
            "generator": "tests/make_check_verdicts.py"}
    body = ",\n".join(rows)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(head, sort_keys=True)[:-1] + ', "cases": {\n' + body + "\n}}\n")


# ---------------------------------------------------------------------- epsd3 check
@dataclass(frozen=True)
class Judgement:
    """What ``epsd3 check`` says about one deck, through the API and through the CLI.

    Attributes
    ----------
    verdict : str or None
        ``report.verdict`` of ``check_text`` (None when it raised).
    cannot_tell : tuple of str
        ``report.cannot_tell``: the commands that made the verdict "cannot tell".
    cli_status : int or None
        The status ``epsd3.cli.main(["check", path])`` returned on the deck's raw bytes.
    crash : str or None
        The exception ``check_text`` or ``main`` raised, as ``where: Type: message``.
    reason : str or None
        The first error check found (``line N: message``), to show beside a wrong refusal.
    """

    verdict: str | None
    cannot_tell: tuple[str, ...]
    cli_status: int | None
    crash: str | None
    reason: str | None = None

    def commands(self) -> list[str]:
        """The commands behind "cannot tell": each entry's backquoted command, else its start.

        An entry is ``file:line: what``; the file and line are dropped, so that the names do
        not depend on the temporary folder.
        """
        names = []
        for entry in self.cannot_tell:
            what = re.sub(r"^.*?:\d+: ", "", entry)
            m = re.search(r"`([^`]+)`", what)
            names.append(m.group(1) if m else " ".join(what.split(":")[0].split()[:3]))
        return list(dict.fromkeys(names))


def judge(case: Case) -> Judgement:
    """Run ``check_text`` and ``epsd3 check`` on a deck written to a temporary folder.

    ``check_text`` gets the bytes decoded as Latin-1 (one character per byte, as LIGGGHTS
    reads them); the CLI reads the file itself. Any exception (``SystemExit`` included) is
    caught and reported in ``crash``.
    """
    from epsd3.analysis.check import check_text
    from epsd3.cli import main

    verdict, cannot_tell, status, crash, reason = None, (), None, None, None
    with tempfile.TemporaryDirectory() as tmp:
        path = fuzz_decks.write_case(case, Path(tmp))
        try:
            report = check_text(case.text.decode("latin-1"), path=str(path), folder=tmp)
            verdict, cannot_tell = report.verdict, tuple(report.cannot_tell)
            reason = next((f"line {p.line}: {p.message}" for p in report.errors), None)
        except (Exception, SystemExit) as err:
            crash = f"check_text: {type(err).__name__}: {err}"
        sink = io.StringIO()
        try:
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
                status = main(["check", str(path)])
        except (Exception, SystemExit) as err:
            crash = crash or f"cli.main: {type(err).__name__}: {err}"
    return Judgement(verdict, cannot_tell, status, crash, reason)


def confusion(refused: dict[str, bool], judged: dict[str, Judgement]) -> Counter:
    """Counts of (LIGGGHTS verdict, check verdict) over the decks judged."""
    return Counter(("refuse" if refused[name] else "accept", j.verdict or "crash")
                   for name, j in judged.items())


def confusion_markdown(table: Counter) -> str:
    """The confusion table as Markdown: LIGGGHTS rows, check columns, totals."""
    cols = [*CHECK_VERDICTS, *(["crash"] if any(c == "crash" for _, c in table) else [])]
    lines = ["| LIGGGHTS \\ check | " + " | ".join(cols) + " | total |",
             "|---" * (len(cols) + 2) + "|"]
    for row in ("accept", "refuse"):
        counts = [table[row, col] for col in cols]
        lines.append(f"| {row} | " + " | ".join(map(str, counts)) + f" | {sum(counts)} |")
    total = [sum(table[row, col] for row in ("accept", "refuse")) for col in cols]
    lines.append("| total | " + " | ".join(map(str, total)) + f" | {sum(total)} |")
    return "\n".join(lines)


def pattern(case: Case) -> str:
    """The pattern a hand-written deck shows: its ``# pattern:`` comment line."""
    for line in case.text.decode("latin-1").splitlines():
        if line.startswith("# pattern:"):
            return line.removeprefix("# pattern:").strip()
    return "?"


def patterns_markdown(cases: list[Case], records: dict[str, dict[str, object]],
                      judged: dict[str, Judgement] | None) -> str:
    """One row per hand-written deck: pattern, deck, LIGGGHTS verdict, check verdict."""
    lines = ["| pattern | deck | LIGGGHTS | epsd3 check |", "|---|---|---|---|"]
    for case in cases:
        rec = records[case.name]
        first = str(rec["error"]).splitlines()[0]
        lig = f"refuse: {first}" if rec["refused"] else "accept"
        j = judged[case.name] if judged else None
        chk = "(not yet judged)" if j is None else j.verdict or f"crash: {j.crash}"
        if j is not None and j.verdict == "refuse" and j.reason:
            chk += f": {j.reason.splitlines()[0]}"
        elif j is not None and j.cannot_tell:
            names = j.commands()
            more = f" and {len(names) - SHOWN} more" if len(names) > SHOWN else ""
            chk += " (" + ", ".join(f"`{c}`" for c in names[:SHOWN]) + more + ")"
        lines.append(f"| {pattern(case)} | `tests/data/decks/in.{case.deck}` | {lig} | {chk} |")
    return "\n".join(lines)


def kinds_markdown(cases: list[Case], records: dict[str, dict[str, object]],
                   judged: dict[str, Judgement] | None) -> str:
    """One row per mutation or variant kind: decks, LIGGGHTS' and check's verdict counts."""
    head = "| kind | decks | LIGGGHTS accepts | LIGGGHTS refuses |"
    if judged:
        head += " check accepts | check refuses | cannot tell | check wrong |"
    lines = [head, "|---" * (head.count("|") - 1) + "|"]
    for kind in dict.fromkeys(case.kind for case in cases):
        group = [case for case in cases if case.kind == kind]
        refused = sum(bool(records[c.name]["refused"]) for c in group)
        row = f"| `{kind}` | {len(group)} | {len(group) - refused} | {refused} |"
        if judged:
            said = Counter(judged[c.name].verdict for c in group)
            wrong = sum(judged[c.name].verdict == ("accept" if records[c.name]["refused"]
                                                   else "refuse") for c in group)
            row += " " + " | ".join(str(said[v]) for v in CHECK_VERDICTS) + f" | {wrong} |"
        lines.append(row)
    return "\n".join(lines)


def replace_between(text: str, marker: str, body: str) -> str:
    """Put ``body`` between ``<!-- marker:begin -->`` and ``<!-- marker:end -->``."""
    begin, end = f"<!-- {marker}:begin -->", f"<!-- {marker}:end -->"
    head, rest = text.split(begin)
    return head + begin + "\n" + body + "\n" + end + rest.split(end, 1)[1]


# ---------------------------------------------------------------------- main
def record_liggghts(cases: list[Case], out: Path, jobs: int) -> int:
    """Run LIGGGHTS on ``cases`` and write ``out``; prints the counts and the time taken."""
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    banner = subprocess.run([liggghts, "-h"], capture_output=True, text=True).stdout
    version = next((line.strip() for line in banner.splitlines() if "LIGGGHTS" in line),
                   "LIGGGHTS")
    start = time.perf_counter()
    with ThreadPoolExecutor(jobs) as pool:
        records = dict(zip((c.name for c in cases),
                           pool.map(lambda c: liggghts_verdict(c, liggghts), cases),
                           strict=True))
    took = time.perf_counter() - start
    write_verdicts(out, records, version)
    refused = sum(r["refused"] for r in records.values())
    timeouts = sum(r["timeout"] for r in records.values())
    print(f"{len(cases)} decks: LIGGGHTS accepts {len(cases) - refused}, refuses {refused} "
          f"({timeouts} timed out); {took:.1f} s with {jobs} jobs -> {out}")
    return 0


def make_restart_file(liggghts: str) -> Path:
    """``tests/data/decks/grain_final.restart``, which the read_restart decks read: LIGGGHTS'
    binary restart file as ``in.write_restart`` writes it at its end."""
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(fuzz_decks.DECKS / "in.write_restart", tmp)
        subprocess.run([liggghts, "-in", "in.write_restart", "-log", "none", "-echo", "none"],
                       cwd=tmp, capture_output=True, timeout=TIMEOUT, check=True)
        target = fuzz_decks.DECKS / RESTART_FILE
        shutil.copy(Path(tmp) / RESTART_FILE, target)
    return target


def write_docs(with_check: bool) -> int:
    """Write the tables of the docs page; with ``with_check``, judge the corpus with check."""
    fuzz, decks = fuzz_decks.mutants(), fuzz_decks.pattern_decks()
    fuzz_records, deck_records = load_verdicts(FUZZ_VERDICTS), load_verdicts(DECK_VERDICTS)
    judged = {case.name: judge(case) for case in fuzz + decks} if with_check else None
    refused = {name: bool(rec["refused"]) for name, rec in (fuzz_records | deck_records).items()}
    text = DOC.read_text()
    if judged:
        text = replace_between(text, "confusion", confusion_markdown(
            confusion(refused, {c.name: judged[c.name] for c in fuzz})))
    text = replace_between(text, "kinds", kinds_markdown(fuzz, fuzz_records, judged))
    text = replace_between(text, "patterns", patterns_markdown(decks, deck_records, judged))
    DOC.write_text(text)
    print(f"tables of {len(fuzz)} mutants and {len(decks)} decks -> {DOC}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--decks", action="store_true",
                       help="the hand-written decks of tests/data/decks instead of the mutants")
    which.add_argument("--docs", action="store_true",
                       help="write epsd3 check's tables into docs/check_corpus.md (no LIGGGHTS)")
    parser.add_argument("--without-check", action="store_true",
                        help="with --docs: only the LIGGGHTS columns (epsd3 check not run)")
    parser.add_argument("--jobs", type=int, default=JOBS, help=f"parallel runs (default {JOBS})")
    args = parser.parse_args(argv)
    if args.docs:
        return write_docs(not args.without_check)
    if args.decks:
        liggghts = shutil.which("liggghts")
        if liggghts is not None:  # record_liggghts says how to get it otherwise
            print(f"restart file -> {make_restart_file(liggghts)}")
        return record_liggghts(fuzz_decks.pattern_decks(), DECK_VERDICTS, args.jobs)
    return record_liggghts(fuzz_decks.mutants(), FUZZ_VERDICTS, args.jobs)


if __name__ == "__main__":
    sys.exit(main())
