"""The deck corpus that measures ``epsd3 check`` against the real LIGGGHTS 3.8.0 (issue 16).

Every case is built deterministically from the nine reference decks of
``tests/data/reference_scripts`` (made fast first: every ``run N`` becomes ``run 20`` and all
dumps but the first are dropped) or read from the hand-written decks of ``tests/data/decks``:

- *mutants*: one change of a named kind (:data:`MUTATIONS`), drawn by a
  :class:`random.Random` seeded with the case name, so a name always gives the same bytes;
- *variants*: the patterns real decks use, ``$x``/``${name}``/``$(expr)`` substitution,
  ``label``/``jump SELF``/``next`` loops, ``if``, ``include`` (:data:`VARIANTS`), each in
  forms LIGGGHTS accepts and forms it refuses.

Each case has a stable name ``deck:kind:index`` and its full text as bytes, plus the files it
reads (an ``include``), which go next to it. ``tests/make_check_verdicts.py`` runs LIGGGHTS on
every case and stores the verdicts; ``tests/test_check_corpus.py`` compares ``epsd3 check``.
"""

from __future__ import annotations

import hashlib
import random
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

DATA = Path(__file__).parent / "data"
REFERENCE = DATA / "reference_scripts"
DECKS = DATA / "decks"
#: Mutants drawn per (reference deck, mutation kind).
PER_KIND = 5
#: The run length every reference deck is cut to (LIGGGHTS and epsd3 stay fast).
RUN_STEPS = 20

NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")
WORDS = ("foo", "yes", "all", "nan", "inf", "one", "e5", "x1", "box", "none")
NUMBERS = ("0", "1", "2", "-1", "0.5", "2.5", "1e5", "1e-3", "10007")
#: Index of the style word of commands that take one (``fix ID group style`` ...).
STYLE_WORD = {"fix": 3, "compute": 3, "dump": 3, "region": 2, "pair_style": 1,
              "atom_style": 1, "units": 1, "neighbor": 2, "lattice": 1, "thermo_style": 1,
              "variable": 2, "create_atoms": 2, "set": 1, "group": 2, "displace_atoms": 2}


@dataclass(frozen=True)
class Case:
    """One deck of the corpus.

    Attributes
    ----------
    name : str
        ``deck:kind:index``, stable across runs of the generator.
    deck, kind : str
        The deck it was made from and the mutation or variant kind (``base`` for the deck
        itself, ``pattern`` for a hand-written deck).
    text : bytes
        The whole deck, as LIGGGHTS reads it (``in.case``).
    files : tuple of (str, bytes)
        Files that go next to the deck (included scripts, data files, meshes).
    """

    name: str
    deck: str
    kind: str
    text: bytes
    files: tuple[tuple[str, bytes], ...] = field(default=())

    @property
    def sha256(self) -> str:
        """The SHA-256 of the deck's bytes, as stored beside its LIGGGHTS verdict."""
        return hashlib.sha256(self.text).hexdigest()


# ---------------------------------------------------------------------- the base decks
def fast_deck(text: str) -> list[str]:
    """A reference deck made fast: ``run N`` (N > 20) becomes ``run 20``, one dump is kept.

    The first ``dump`` is kept with its ``dump_modify`` and ``undump`` lines; the other dumps
    and the lines naming them are dropped. Everything else stays as it is.
    """
    lines = text.splitlines()
    dumps = [line.split()[1] for line in lines if line.startswith("dump ")]
    dropped = set(dumps[1:])
    out = []
    for line in lines:
        words = line.split()
        if words[:1] in (["dump"], ["dump_modify"], ["undump"]) and words[1] in dropped:
            continue
        if words[:1] == ["run"] and int(words[1]) > RUN_STEPS:
            line = f"run {RUN_STEPS}"
        out.append(line)
    return out


def base_decks() -> dict[str, list[str]]:
    """The nine reference decks, made fast, by name (``roll_plane_base`` ...)."""
    return {path.name.removeprefix("in."): fast_deck(path.read_text())
            for path in sorted(REFERENCE.glob("in.*"))}


def encode(lines: list[str]) -> bytes:
    """Lines joined as LIGGGHTS reads them (UTF-8, a newline after each)."""
    return ("\n".join(lines) + "\n").encode()


def commands(lines: list[str]) -> list[int]:
    """Indices of the lines that hold a command (not blank, not a comment)."""
    return [i for i, line in enumerate(lines) if line.strip() and not line.startswith("#")]


def _replace_word(line: str, k: int, new: str) -> str:
    words = line.split()
    words[k] = new
    return " ".join(words)


def _pick(rng: random.Random, lines: list[str], test: Callable[[list[str]], bool]) -> int:
    """A random command line whose words pass ``test``."""
    return rng.choice([i for i in commands(lines) if test(lines[i].split())])


# ---------------------------------------------------------------------- mutation kinds
def cut_short(lines: list[str], rng: random.Random) -> bytes:
    """Drop the last 1..4 words of a command (at least its name stays)."""
    i = _pick(rng, lines, lambda w: len(w) >= 2)
    words = lines[i].split()
    n = rng.randint(1, min(4, len(words) - 1))
    return encode([*lines[:i], " ".join(words[:-n]), *lines[i + 1:]])


def add_argument(lines: list[str], rng: random.Random) -> bytes:
    """Append one argument, a number or a word, to a command."""
    i = rng.choice(commands(lines))
    extra = rng.choice(NUMBERS + WORDS)
    return encode([*lines[:i], f"{lines[i]} {extra}", *lines[i + 1:]])


def number_to_word(lines: list[str], rng: random.Random) -> bytes:
    """Put a word where a command has a number."""
    i = _pick(rng, lines, lambda w: any(NUMBER.fullmatch(x) for x in w))
    words = lines[i].split()
    k = rng.choice([j for j, x in enumerate(words) if NUMBER.fullmatch(x)])
    return encode([*lines[:i], _replace_word(lines[i], k, rng.choice(WORDS)), *lines[i + 1:]])


def word_to_number(lines: list[str], rng: random.Random) -> bytes:
    """Put a number where a command has a word (never the command name)."""
    i = _pick(rng, lines, lambda w: any(not NUMBER.fullmatch(x) for x in w[1:]))
    words = lines[i].split()
    k = rng.choice([j for j, x in enumerate(words) if j and not NUMBER.fullmatch(x)])
    return encode([*lines[:i], _replace_word(lines[i], k, rng.choice(NUMBERS)), *lines[i + 1:]])


def insert_bytes(lines: list[str], rng: random.Random) -> bytes:
    """Bytes that are not plain ASCII text where LIGGGHTS may meet them.

    One of: a Latin-1 byte in a comment, a NUL inside a command, a tab between (or before)
    words, a UTF-8 character in a word, CRLF line ends, a UTF-8 byte order mark.
    """
    raw = [line.encode() for line in lines]
    i = rng.choice(commands(lines))
    form = rng.randrange(6)
    if form == 0:
        raw.insert(i, rng.choice([b"# caf\xe9 at 20\xb0C", b"# \xb5m and \xe4\xf6\xfc"]))
        raw[i + 1] += rng.choice([b"", b"  # 5 \xb5m"])
    elif form == 1:
        cut = rng.randint(0, len(raw[i]))
        raw[i] = raw[i][:cut] + b"\x00" + raw[i][cut:]
    elif form == 2:
        raw[i] = rng.choice([raw[i].replace(b" ", b"\t", 1), b"\t" + raw[i],
                             raw[i].replace(b" ", b" \t ")])
    elif form == 3:
        words = raw[i].split(b" ")
        k = rng.randrange(len(words))
        cut = rng.randint(0, len(words[k]))
        words[k] = words[k][:cut] + rng.choice(["é", "µ", "²", "–"]).encode() + words[k][cut:]
        raw[i] = b" ".join(words)
    elif form == 4:
        return b"".join(line + b"\r\n" for line in raw)
    else:
        raw[0] = b"\xef\xbb\xbf" + raw[0]
    return b"".join(line + b"\n" for line in raw)


def nest_parentheses(lines: list[str], rng: random.Random) -> bytes:
    """Wrap a variable formula (or a term of it) in nested parentheses, balanced or not."""
    i = _pick(rng, lines, lambda w: w[0] == "variable" and len(w) >= 4
              and w[2] in ("equal", "atom"))
    name, style, formula = lines[i].split(None, 3)[1:]
    quoted = formula.startswith('"')
    body = formula.strip('"')
    depth = rng.choice([1, 3, 30, 300, 1000])
    form = rng.randrange(4)
    if form == 0:
        body = "(" * depth + body + ")" * depth
    elif form == 1:  # one parenthesis too many on one side
        extra = rng.randrange(2)
        body = "(" * (depth + extra) + body + ")" * (depth + 1 - extra)
    elif form == 2:  # nest the first number of the formula only
        m = NUMBER.search(body)
        body = body[:m.start()] + "(" * depth + m.group() + ")" * depth + body[m.end():]
    else:  # empty parentheses added
        body = body + "*" + "(" * depth + ")" * depth
    line = f'variable {name} {style} "{body}"' if quoted else f"variable {name} {style} {body}"
    return encode([*lines[:i], line, *lines[i + 1:]])


def repeat_command(lines: list[str], rng: random.Random) -> bytes:
    """Give a command twice: right after itself or at a later place."""
    i = rng.choice(commands(lines))
    j = i + 1 if rng.random() < 0.5 else rng.randint(i + 1, len(lines))
    return encode([*lines[:j], lines[i], *lines[j:]])


def drop_line(lines: list[str], rng: random.Random) -> bytes:
    """Leave one command out."""
    i = rng.choice(commands(lines))
    return encode(lines[:i] + lines[i + 1:])


def _misspelt(word: str, rng: random.Random) -> str:
    """One typing slip: two letters swapped, one dropped or doubled, a capital letter."""
    k = rng.randrange(len(word))
    slips = [word[:k] + word[k + 1:], word[:k] + word[k] + word[k:], word.capitalize()]
    if len(word) >= 2:
        k = min(k, len(word) - 2)
        slips.append(word[:k] + word[k + 1] + word[k] + word[k + 2:])
    slips = [s for s in slips if s and s != word]
    return rng.choice(slips)


def misspell(lines: list[str], rng: random.Random) -> bytes:
    """Misspell a command name, its style word or one of its keywords."""
    i = rng.choice(commands(lines))
    words = lines[i].split()
    style = STYLE_WORD.get(words[0])
    keywords = [j for j, x in enumerate(words) if j and not NUMBER.fullmatch(x) and len(x) > 1]
    target = rng.choice(["command", "style", "keyword"])
    if target == "style" and style is not None and style < len(words):
        k = style
    elif target == "keyword" and keywords:
        k = rng.choice(keywords)
    else:
        k = 0
    return encode([*lines[:i], _replace_word(lines[i], k, _misspelt(words[k], rng)),
                   *lines[i + 1:]])


def swap_lines(lines: list[str], rng: random.Random) -> bytes:
    """Exchange two commands: neighbours half the time, any two otherwise."""
    cmd = commands(lines)
    a = rng.randrange(len(cmd) - 1)
    b = a + 1 if rng.random() < 0.5 else rng.choice([k for k in range(len(cmd)) if k != a])
    i, j = cmd[a], cmd[b]
    out = list(lines)
    out[i], out[j] = out[j], out[i]
    return encode(out)


MUTATIONS: dict[str, Callable[[list[str], random.Random], bytes]] = {
    f.__name__: f for f in (cut_short, add_argument, number_to_word, word_to_number,
                            insert_bytes, nest_parentheses, repeat_command, drop_line,
                            misspell, swap_lines)
}


# ---------------------------------------------------------------------- variant kinds
# A variant form takes the deck's lines and gives the new lines and the files it needs.
Variant = tuple[list[str], dict[str, str]]


def _find(lines: list[str], prefix: str) -> int:
    return next(i for i, line in enumerate(lines) if line.startswith(prefix))


def _edit(lines: list[str], prefix: str, *new: str) -> list[str]:
    """Replace the first line starting with ``prefix`` by the lines ``new``."""
    i = _find(lines, prefix)
    return [*lines[:i], *new, *lines[i + 1:]]


def _value(lines: list[str], prefix: str) -> str:
    return lines[_find(lines, prefix)].split()[-1]


def _last_run(lines: list[str]) -> int:
    return max(i for i, line in enumerate(lines) if line.startswith("run "))


def _substitution(lines: list[str], form: int) -> Variant:
    """``${name}`` and ``$x`` substitution of numbers, style words and property names."""
    m5 = lines[_find(lines, "fix m5 ")]
    if form == 0:
        return _edit(lines, "fix m5 ", f"variable rmu equal {m5.split()[-1]}",
                     m5.rsplit(" ", 1)[0] + " ${rmu}"), {}
    if form == 1:
        return _edit(lines, "fix m7 ", "variable k equal 2.25",
                     "fix m7 all property/global rollingStiffness scalar $k"), {}
    if form == 2:
        out = [line.replace("rolling_friction epsd3", "rolling_friction ${rf}") for line in lines]
        i = _find(out, "pair_style")
        return [*out[:i], "variable rf string epsd3", *out[i:]], {}
    if form == 3:  # the documented name, hidden behind a variable: LIGGGHTS refuses
        return _edit(lines, "fix m7 ", "variable kname string coeffRollingStiffness",
                     "fix m7 all property/global ${kname} scalar 2.25"), {}
    if form == 4:  # a variable that was never defined
        return _edit(lines, "timestep", "timestep ${dt_never_defined}"), {}
    if form == 5:
        return _edit(lines, "timestep", "variable ts index 1e-05", "timestep ${ts}"), {}
    # a one-letter name without braces takes only its first letter: $ts is ${t}s
    return _edit(lines, "timestep", "variable ts index 1e-05", "timestep $ts"), {}


def _immediate(lines: list[str], form: int) -> Variant:
    """``$(expr)``: a formula evaluated when the line is read."""
    if form == 0:
        return _edit(lines, "timestep", "timestep $(1e-5*1.0)"), {}
    if form == 1:
        m5 = lines[_find(lines, "fix m5 ")]
        return _edit(lines, "fix m5 ", m5.rsplit(" ", 1)[0] + " $(0.05+0.05)"), {}
    if form == 2:
        return _edit(lines, "fix m7 ", "variable half equal 0.5",
                     "fix m7 all property/global rollingStiffness scalar $(v_half*4.5)"), {}
    if form == 3:
        return _edit(lines, "timestep", "timestep $(1e-5/0)"), {}
    if form == 4:
        return _edit(lines, "timestep", "timestep $(sqrt(-1e-10))"), {}
    if form == 5:
        return _edit(lines, "timestep", "timestep $(1e-5"), {}
    i = _last_run(lines)
    return [*lines[:i], "run $(10*2)"], {}


def _loop(lines: list[str], form: int) -> Variant:
    """``label``/``jump SELF``/``next`` loops around the last ``run``."""
    i = _last_run(lines)
    head = lines[:i]
    if form == 0:
        return [*head, "variable i loop 3", "label again", "run 5", "next i",
                "jump SELF again"], {}
    if form == 1:
        return [*head, "variable t index 5 10 5", "label again", "run $t", "next t",
                "jump SELF again"], {}
    if form == 2:  # the label is never defined
        return [*head, "variable i loop 2", "label again", "run 5", "next i",
                "jump SELF agian"], {}
    if form == 3:
        return [*head, "variable i loop 4", "label again",
                'if "$i > 2" then "jump SELF done"', "run 5", "next i", "jump SELF again",
                "label done", "run 1"], {}
    if form == 4:  # next of a variable that does not exist
        return [*head, "run 5", "next nothere"], {}
    # a loop variable used in a property before the run
    return [*lines[:_find(lines, "fix m7 ")], "variable j loop 1",
            "fix m7 all property/global rollingStiffness scalar $(2.0+0.25*v_j)",
            *lines[_find(lines, "fix m7 ") + 1:]], {}


def _if(lines: list[str], form: int) -> Variant:
    """``if "cond" then "cmd" [else "cmd"]`` around commands of the deck."""
    i = _last_run(lines)
    head = lines[:i]
    if form == 0:
        return [*head, "variable x equal 2", 'if "${x} > 1" then "run 5" else "run 10"'], {}
    if form == 1:
        return [*head, 'if "1 > 2" then "quit"', "run 5"], {}
    if form == 2:  # no then
        return [*head, 'if "1 < 2" "run 5"'], {}
    if form == 3:  # the refused property line, reached through if
        return _edit(lines, "fix m7 ", 'if "1 < 2" then "fix m7 all property/global '
                                       'coeffRollingStiffness scalar 2.25"'), {}
    if form == 4:
        return [*head, "variable model string hertz",
                'if "${model} == hertz" then "run 5" else "run 3"'], {}
    if form == 5:
        return _edit(lines, "fix m7 ", 'if "1 > 2" then "print never" else "fix m7 all '
                                       'property/global rollingStiffness scalar 2.25"'), {}
    return [*head, 'if "1 < 2" then "run 3" "run 4"'], {}


def _include(lines: list[str], form: int) -> Variant:
    """``include`` of a second file next to the deck."""
    props = [line for line in lines if line.startswith("fix m")]
    rest = [line for line in lines if not line.startswith("fix m")]
    at = _find(lines, "fix m1 ")
    with_include = [*rest[:at], "include in.props", *rest[at:]]
    if form == 0:
        return with_include, {"in.props": "\n".join(props) + "\n"}
    if form == 1:  # the included file is not there
        return with_include, {}
    if form == 2:
        bad = [p.replace("rollingStiffness", "coeffRollingStiffness") for p in props]
        return with_include, {"in.props": "\n".join(bad) + "\n"}
    if form == 3:  # an include inside the include
        return with_include, {"in.props": "\n".join(props[:3]) + "\ninclude in.more\n",
                              "in.more": "\n".join(props[3:]) + "\n"}
    if form == 4:
        m7 = "fix m7 all property/global rollingStiffness scalar ${kfac}"
        return _edit(lines, "fix m7 ", "include in.vars", m7), {"in.vars": "variable kfac "
                                                                           "equal 2.25\n"}
    # the file name itself from a variable
    return [*rest[:at], "variable pfile string in.props", "include ${pfile}", *rest[at:]], {
        "in.props": "\n".join(props) + "\n"}


VARIANTS: dict[str, tuple[Callable[[list[str], int], Variant], int]] = {
    "substitution": (_substitution, 7),
    "immediate": (_immediate, 7),
    "loop": (_loop, 6),
    "if": (_if, 7),
    "include": (_include, 6),
}
#: Each variant form is made from every VARIANT_STRIDE-th reference deck.
VARIANT_STRIDE = 3


# ---------------------------------------------------------------------- the corpus
def mutants() -> list[Case]:
    """All mutants and variants of the reference decks, and the fast decks themselves."""
    cases = []
    decks = base_decks()
    for deck, lines in decks.items():
        text = encode(lines)
        cases.append(Case(f"{deck}:base:0", deck, "base", text))
        seen = {text}
        for kind, mutate in MUTATIONS.items():
            for index in range(PER_KIND):
                name = f"{deck}:{kind}:{index}"
                rng = random.Random(name)
                new = mutate(lines, rng)
                for _ in range(50):  # draw again until the mutant is new
                    if new not in seen:
                        break
                    new = mutate(lines, rng)
                seen.add(new)
                cases.append(Case(name, deck, kind, new))
    for k, (deck, lines) in enumerate(decks.items()):
        for kind, (make, forms) in VARIANTS.items():
            for form in range(forms):
                if (k + form) % VARIANT_STRIDE:
                    continue
                new, files = make(lines, form)
                cases.append(Case(f"{deck}:{kind}:{form}", deck, kind, encode(new),
                                  tuple((n, t.encode()) for n, t in sorted(files.items()))))
    return cases


def pattern_decks() -> list[Case]:
    """The hand-written decks of ``tests/data/decks`` (``in.NAME``), with their support files.

    Every other file of the folder (meshes, data files, included scripts) goes next to each
    deck, as it would in a case folder.
    """
    support = tuple((p.name, p.read_bytes()) for p in sorted(DECKS.iterdir())
                    if p.is_file() and not p.name.startswith("in.")
                    and p.suffix not in (".json", ".md"))
    return [Case(f"{p.name.removeprefix('in.')}:pattern:0", p.name.removeprefix("in."),
                 "pattern", p.read_bytes(), support)
            for p in sorted(DECKS.glob("in.*"))]


def write_case(case: Case, folder: Path) -> Path:
    """Write the deck as ``folder/in.case`` and its files beside it; returns the deck path."""
    for name, data in case.files:
        (folder / name).write_bytes(data)
    path = folder / "in.case"
    path.write_bytes(case.text)
    return path
