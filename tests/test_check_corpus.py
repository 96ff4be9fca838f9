"""``epsd3 check`` against the verdicts of the real LIGGGHTS 3.8.0 on the deck corpus (issue 16).

The corpus (``tests/fuzz_decks.py``): mutants and variants of the nine reference decks and the
hand-written decks of ``tests/data/decks``. Their LIGGGHTS verdicts are stored in
``tests/data/fuzz/verdicts.json`` and ``tests/data/decks/verdicts.json`` by
``tests/make_check_verdicts.py``. For every deck, through ``check_text`` and through
``epsd3 check`` on the raw bytes:

- no exception ever leaves ``check_text`` or ``epsd3.cli.main``;
- check never says "accept" where LIGGGHTS refuses, never "refuse" where LIGGGHTS runs;
  "cannot tell" is allowed, counted, and names the commands that caused it.

``pytest -s`` prints the confusion table. The ``liggghts`` tests run LIGGGHTS again (a sample of
30 decks; all of them with ``-m slow``) and compare with the stored verdicts.
"""

from __future__ import annotations

import random
import shutil
from collections import Counter
from concurrent.futures import ThreadPoolExecutor

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzz_decks
import make_check_verdicts as mcv

FUZZ = fuzz_decks.mutants()
DECKS = fuzz_decks.pattern_decks()
CASES = {case.name: case for case in FUZZ + DECKS}
RECORDS = mcv.load_verdicts(mcv.FUZZ_VERDICTS) | mcv.load_verdicts(mcv.DECK_VERDICTS)
LIGGGHTS = shutil.which("liggghts")
#: What LIGGGHTS did, as check's verdict names it.
TRUTH = {name: "refuse" if rec["refused"] else "accept" for name, rec in RECORDS.items()}
#: Every SAMPLE_STRIDE-th deck (by name) is run again by the live test: about 30 decks.
SAMPLE_STRIDE = len(CASES) // 30


# ---------------------------------------------------------------------- the corpus itself
def test_stored_verdicts_belong_to_the_corpus():
    """Every deck has a stored LIGGGHTS verdict made from exactly its bytes."""
    assert set(RECORDS) == set(CASES)
    stale = [name for name, case in CASES.items()
             if RECORDS[name]["sha256"] != case.sha256]
    assert not stale, f"regenerate with tests/make_check_verdicts.py: {stale[:5]}"


def test_corpus_covers_every_kind_and_both_outcomes():
    kinds = Counter(case.kind for case in FUZZ)
    assert all(kinds[kind] >= 40 for kind in fuzz_decks.MUTATIONS), kinds
    assert sum(kinds[kind] for kind in fuzz_decks.MUTATIONS) >= 400
    assert sum(kinds[kind] for kind in fuzz_decks.VARIANTS) >= 40
    assert {case.deck for case in FUZZ} == set(fuzz_decks.base_decks())
    assert len(DECKS) >= 20
    for group in (FUZZ, DECKS):
        outcomes = Counter(TRUTH[case.name] for case in group)
        assert outcomes["accept"] >= 5 and outcomes["refuse"] >= 5, outcomes
    assert all(TRUTH[case.name] == "accept" for case in FUZZ if case.kind == "base")


def test_mutants_are_deterministic():
    again = fuzz_decks.mutants()
    assert [(c.name, c.text, c.files) for c in again] == [(c.name, c.text, c.files) for c in FUZZ]


# ---------------------------------------------------------------------- check against LIGGGHTS
@pytest.fixture(scope="module")
def judged() -> dict[str, mcv.Judgement]:
    return {name: mcv.judge(case) for name, case in CASES.items()}


@pytest.mark.parametrize("name", list(CASES))
def test_no_exception(name, judged):
    assert judged[name].crash is None, judged[name].crash


@pytest.mark.parametrize("name", list(CASES))
def test_never_a_false_verdict(name, judged):
    j, truth = judged[name], TRUTH[name]
    rec = RECORDS[name]
    why = f"LIGGGHTS: {truth} ({rec['error']} {rec['where']})"
    assert j.verdict in mcv.CHECK_VERDICTS, why
    assert j.verdict in (truth, "cannot tell"), f"check_text: {j.verdict} ({j.reason}); {why}"
    if j.verdict == "cannot tell":
        assert j.cannot_tell, "a 'cannot tell' verdict names the commands that caused it"
    assert j.cli_status in mcv.CLI_STATUS, f"epsd3 check exit status {j.cli_status}; {why}"
    cli = mcv.CLI_STATUS[j.cli_status]
    assert cli in (truth, "cannot tell"), f"epsd3 check says {cli}; {why}"


def test_confusion_table(judged):
    """Print the tables (``pytest -s``); the agreement itself is asserted per deck above."""
    refused = {name: truth == "refuse" for name, truth in TRUTH.items()}
    for title, group in (("mutants and variants", FUZZ), ("hand-written decks", DECKS)):
        table = mcv.confusion(refused, {c.name: judged[c.name] for c in group})
        print(f"\nepsd3 check against LIGGGHTS 3.8.0, {len(group)} {title}:")
        print(mcv.confusion_markdown(table))
    told = Counter(c for j in judged.values() for c in j.commands())
    print("\ncommands behind 'cannot tell':", dict(told.most_common()))
    print(mcv.patterns_markdown(DECKS, RECORDS, judged))
    assert sum(mcv.confusion(refused, judged).values()) == len(CASES)


# ---------------------------------------------------------------------- live LIGGGHTS
def _rerun(names: list[str]) -> dict[str, dict[str, object]]:
    with ThreadPoolExecutor(mcv.JOBS) as pool:
        fresh = pool.map(lambda n: mcv.liggghts_verdict(CASES[n], LIGGGHTS), names)
        return dict(zip(names, fresh, strict=True))


def _assert_same(fresh: dict[str, dict[str, object]]) -> None:
    keys = ("refused", "error", "where", "timeout", "sha256")
    changed = {name: (RECORDS[name], rec) for name, rec in fresh.items()
               if any(RECORDS[name][k] != rec[k] for k in keys)}
    assert not changed, changed


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_stored_verdicts_still_hold_live():
    _assert_same(_rerun(sorted(CASES)[::SAMPLE_STRIDE]))


@pytest.mark.slow
@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
def test_all_stored_verdicts_hold_live():
    _assert_same(_rerun(sorted(CASES)))


# ---------------------------------------------------------------------- fresh mutants, live
@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@settings(max_examples=25, deadline=None)
@given(deck=st.sampled_from(sorted(fuzz_decks.base_decks())),
       kind=st.sampled_from(sorted(fuzz_decks.MUTATIONS)),
       seed=st.integers(0, 2**32 - 1), twice=st.booleans())
def test_fresh_mutants_never_get_a_false_verdict_live(deck, kind, seed, twice):
    """Hypothesis draws mutants the stored corpus does not have (one or two changes, any
    seed) and asks the binary itself: check may say "cannot tell", never the wrong thing."""
    rng = random.Random(seed)
    lines = list(fuzz_decks.base_decks()[deck])
    text = fuzz_decks.MUTATIONS[kind](lines, rng)
    if twice:  # a second change on top of the first
        again = text.decode("latin-1").split("\n")
        text = fuzz_decks.MUTATIONS[rng.choice(sorted(fuzz_decks.MUTATIONS))](again, rng)
    case = fuzz_decks.Case(f"{deck}:{kind}:fresh", deck, kind, text)
    truth = mcv.liggghts_verdict(case, LIGGGHTS)
    judgement = mcv.judge(case)
    assert judgement.crash is None, judgement.crash
    wrong = {"accept": "refuse", "refuse": "accept"}[
        "refuse" if truth["refused"] else "accept"]
    assert judgement.verdict != wrong, (judgement, truth, text.decode("latin-1"))
