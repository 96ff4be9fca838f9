"""The words of ``fix insert/pack`` and ``fix insert/rate/region``, read as LIGGGHTS reads them.

Mirrors the constructors of LIGGGHTS 3.8.0's ``FixInsert`` (``src/fix_insert.cpp``), then
``FixInsertPack`` (``src/fix_insert_pack.cpp``) and ``FixInsertRateRegion``
(``src/fix_insert_rate_region.cpp``): each reads its own keywords until it meets one it does
not know, so the keywords of ``FixInsert`` (``distributiontemplate``, ``nparticles``,
``insert_every``, ``vel``...) must come before those of the region (``region``,
``particles_in_region``...), and LIGGGHTS' "unknown keyword" stops a deck that mixes them.
``FixInsert::sanity_check`` runs between the two parts, as in LIGGGHTS, with its rule that
the seeds of the insertion, of its distribution and of the distribution's templates all
differ.

What epsd3 does not follow is refused here: ``set_property`` (it needs a ``fix
property/atom``) and ``compress_tags yes`` (it renumbers the atoms in LIGGGHTS' local order).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from epsd3.cnumber import atof, atoi, int_cast
from epsd3.errors import ParseError
from epsd3.lexer import Command
from epsd3.liggghts.commands.common import SUBSET
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.grammar.words import fix_error, refusal
from epsd3.liggghts.particle_templates import Distribution

__all__ = ["SEED_HINT", "InsertSettings", "parse_insert"]

#: The seeds LIGGGHTS suggests in its seed messages.
SEED_HINT = ("15485863, 15485867, 32452843, 32452867, 49979687, 49979693, 67867967, 67867979, "
             "86028121, 86028157")


@dataclass
class InsertSettings:
    """What the words of one insertion fix set (LIGGGHTS' member names in parentheses).

    Attributes
    ----------
    seed : int
        Of the fix's generator.
    distribution : Distribution
        ``distributiontemplate``.
    maxattempt : int
        Attempts per sphere (50).
    ninsert : int
        ``nparticles``, or from ``mass`` at the run (insert/rate/region).
    ninsert_exists : bool
        False for ``nparticles INF`` or ``mass INF``, and for insert/pack.
    massinsert, massflowrate, nflowrate : float
        ``mass`` (kg), ``massrate`` (kg/s), ``particlerate`` (1/s).
    insert_every : int
        Steps between insertions, 0 for ``once``, -1 if not given.
    first_ins_step : int
        ``start``: the first insertion step (the step after the fix by default).
    overlapcheck, all_in, exact, verbose : bool
        ``overlapcheck`` (yes), ``all_in`` (no), ``random_distribute exact`` (yes, else
        ``uncorrelated``), ``verbose`` (yes).
    velocity : {"constant", "uniform", "gaussian"}
        ``vel`` style, with ``v_insert`` and ``v_fluct`` (m/s).
    omega : tuple of float
        ``omega constant`` (rad/s).
    quat_random : bool
        ``orientation random``: three draws per attempt, which spheres do not use.
    quaternion : tuple of float
        ``orientation constant`` (checked to be a unit quaternion; a sphere has no use for it).
    region, volumefraction, ntotal_region, masstotal_region, ntry_mc, warn_region, check_border
        The region's keywords (``check_border`` is ``check_dist_from_subdomain_border``).
    insertion_face, extrude_length, duration, parallel
        insert/stream's keywords: the ``fix mesh/surface`` ID, the extrusion in m (0 if not
        given), ``duration`` in steps (0 if not given; ``duration_time`` over the time
        step), ``parallel``; ``ntry_mc`` is its too.
    """

    seed: int
    distribution: Distribution
    first_ins_step: int
    maxattempt: int = 50
    ninsert: int = 0
    ninsert_exists: bool = True
    massinsert: float = 0.0
    massflowrate: float = 0.0
    nflowrate: float = 0.0
    insert_every: int = -1
    overlapcheck: bool = True
    all_in: bool = False
    exact: bool = True
    verbose: bool = True
    velocity: str = "constant"
    v_insert: tuple[float, float, float] = (0.0, 0.0, 0.0)
    v_fluct: tuple[float, float, float] = (0.0, 0.0, 0.0)
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat_random: bool = False
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    region: str | None = None
    volumefraction: float = 0.0
    ntotal_region: int = 0
    masstotal_region: float = 0.0
    ntry_mc: int = 100000
    warn_region: bool = True
    check_border: bool = True
    insertion_face: str | None = None
    extrude_length: float = 0.0
    duration: int = 0
    parallel: bool = False


def parse_insert(cmd: Command, *, step: int, dt: float | None,
                 distributions: Mapping[str, Distribution | None], regions: object,
                 fixes: Mapping[str, str] | None = None) -> InsertSettings:
    """Read ``fix ID group insert/pack|insert/rate/region|insert/stream seed S ...`` as
    LIGGGHTS does.

    Parameters
    ----------
    cmd : Command
        The whole ``fix`` command.
    step : int
        The current step (``start`` must be after it).
    dt : float or None
        The time step if set (``insert_every_time``).
    distributions : mapping
        Every fix ID defined so far: its :class:`Distribution`, or None for another fix.
    regions : container of str
        The region IDs defined so far.
    fixes : mapping of str to str, optional
        The style of every fix defined so far, by ID (insert/stream's ``insertion_face``).

    Raises
    ------
    LiggghtsRefusal
        Where LIGGGHTS stops, with its message.
    UnsupportedError
        For ``set_property`` (and insert/stream's ``save_template``).
    """
    words, style = cmd.args, cmd.args[2]

    def error(message: str) -> ParseError:
        if len(message) <= 2:  # Error::fix_error prints no message that short
            return refusal(cmd, f"Illegal fix {style} (id {words[0]}) command")
        return fix_error(cmd, message)

    if len(words) < 7:
        raise error("not enough arguments")
    if words[3] != "seed":
        raise error("expecting keyword 'seed'")
    seed = random_seed(cmd, words[4])
    values: dict = {"first_ins_step": step + 1}
    distribution = None
    i = 5
    while i < len(words) and words[i] in _COMMON:
        key = words[i]
        w = list(words[i:i + _width(words, i)])
        if len(w) < _width(words, i):  # orientation constant with too few numbers: ""
            raise error(_SHORT.get(key, "") if key != "orientation" or len(w) < 2 else "")
        if key == "vel" and w[1] in ("uniform", "gaussian") and len(w) < 8:
            raise error(f"not enough keyword for '{w[1]}'")
        if key == "distributiontemplate":
            distribution = distributions.get(w[1])
            if distribution is None:
                raise error("Fix insert requires you to define a valid ID for a fix of type "
                            "particledistribution/discrete")
        elif key == "set_property":
            raise cmd.unsupported(f"fix {style} keyword set_property is {SUBSET} (it sets a "
                                  "fix property/atom)")
        elif key == "compress_tags":
            if w[1] not in ("yes", "no"):
                raise error("expecting 'yes' or 'no' after 'compress_tags'")
            if w[1] == "yes":
                raise cmd.unsupported(f"fix {style} compress_tags yes is {SUBSET}: it "
                                      "renumbers every atom in LIGGGHTS' local (spatially "
                                      "sorted) order")
        else:
            _COMMON[key](values, w, error, dt, step)
        i += len(w)
    if distribution is None:
        raise error("have to define a 'distributiontemplate'")
    settings = InsertSettings(seed, distribution, **values)
    _sanity_check(cmd, settings, error)
    if style == "insert/stream":
        _stream_words(cmd, settings, words[i:], error, fixes or {}, dt)
        return settings
    while i < len(words):
        key = words[i]
        if key == "some_arg" and style != "insert/pack":
            break  # FixInsertRateRegion's parser stops there without a word (3.8.0 as is)
        if key not in _REGION:
            raise error("unknown keyword" if style == "insert/pack"
                        else "unknown keyword or wrong keyword order")
        if i + 2 > len(words):
            raise error("")
        _REGION[key](settings, words[i + 1], error, regions)
        i += 2
    if style == "insert/pack":
        settings.ninsert_exists = False
    return settings


def _width(words: tuple[str, ...], i: int) -> int:
    """Words of the ``FixInsert`` keyword at ``i``, itself included."""
    key, arg = words[i], words[i + 1] if i + 1 < len(words) else ""
    if key == "vel":
        return 8 if arg in ("uniform", "gaussian") else 5
    if key == "orientation":
        return 6 if arg == "constant" else 2
    return {"omega": 5, "set_property": 3}.get(key, 2)


#: The message of a ``FixInsert`` keyword without enough words ("" for most).
_SHORT = {"vel": "not enough keyword for 'vel'", "compress_tags": "not enough arguments for "
          "compress_tags", "orientation": "not enough arguments for 'orientation'"}


def _sanity_check(cmd: Command, s: InsertSettings, error: Callable[[str], ParseError]) -> None:
    """``FixInsert::sanity_check``: contradictions, and distinct seeds."""
    q = s.quaternion
    if abs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0) > 1e-10:
        raise error("quaternion not valid")
    if s.ninsert > 0 and s.massinsert > 0.0:
        raise error("must not define both 'nparticles' and 'mass'")
    if s.nflowrate > 0.0 and s.massflowrate > 0.0:
        raise error("must not define both 'particlerate' and 'massrate'")
    if s.insert_every == 0 and (s.massflowrate > 0.0 or s.nflowrate > 0.0):
        raise error("must not define 'particlerate' or 'massrate' for 'insert_every' = 0")
    d = s.distribution
    seeds = [s.seed, d.random.seed] + [t.seed for t in d.templates]
    if len(set(seeds)) != len(seeds):
        style, fix_id = cmd.args[2], cmd.args[0]
        raise refusal(cmd, f"Fix {style}, ID {fix_id}: Random number generation: It is "
                           "required that all the random seeds of this fix insert/*, the "
                           f"random seed of particle distribution fix (id {d.fix_id}) template "
                           "and all random seeds of the fix particletemplate/* commands used "
                           f"by particle distribution fix (id {d.fix_id}) are different Hint: "
                           f"possible valid (different) seeds would be the following numbers: "
                           f"{SEED_HINT}")


# --------------------------------------------------------------------------- FixInsert's words
def _count(values: dict, w: list[str], error, dt, step) -> None:
    key = {"nparticles": "ninsert", "mass": "massinsert"}[w[0]]
    if w[1] == "INF":
        values["ninsert_exists"] = False
    else:
        values[key] = int_cast(atof(w[1])) if key == "ninsert" else atof(w[1])


def _rate(values: dict, w: list[str], error, dt, step) -> None:
    values[{"massrate": "massflowrate", "particlerate": "nflowrate"}[w[0]]] = atof(w[1])


def _every(values: dict, w: list[str], error, dt, step) -> None:
    if w[1] == "once":
        every = 0
    elif w[0] == "insert_every_time":
        if dt is None:
            raise error("need so set 'timestep' before")
        every = int_cast(atof(w[1]) / dt)
    else:
        every = atoi(w[1])
    if every < 0:
        raise error("insert_every must be >= 0")
    values["insert_every"] = every


def _start(values: dict, w: list[str], error, dt, step) -> None:
    first = atoi(w[1])
    if first < step + 1:
        raise error("'start' step can not be before current step")
    values["first_ins_step"] = first


def _flag(name: str, yes: str = "yes", no: str = "no") -> Callable:
    def read(values: dict, w: list[str], error, dt, step) -> None:
        if w[1] not in (yes, no):
            raise error("")
        values[name] = w[1] == yes
    return read


def _vel(values: dict, w: list[str], error, dt, step) -> None:
    if w[1] not in ("constant", "uniform", "gaussian"):
        raise error("expecting keyword 'constant' or 'uniform' or 'gaussian' after keyword "
                    "'vel'")
    values["velocity"] = w[1]
    values["v_insert"] = tuple(atof(x) for x in w[2:5])
    if w[1] != "constant":
        values["v_fluct"] = tuple(atof(x) for x in w[5:8])


def _omega(values: dict, w: list[str], error, dt, step) -> None:
    if w[1] != "constant":
        raise error("expecting keyword 'constant' after keyword 'omega'")
    values["omega"] = tuple(atof(x) for x in w[2:5])


def _orientation(values: dict, w: list[str], error, dt, step) -> None:
    if w[1] not in ("random", "template", "constant"):
        raise error("expecting 'random', template' or 'constant' after keyword 'quat'")
    values["quat_random"] = w[1] == "random"
    if w[1] == "constant":
        values["quaternion"] = tuple(atof(x) for x in w[2:6])


def _int(name: str) -> Callable:
    def read(values: dict, w: list[str], error, dt, step) -> None:
        values[name] = atoi(w[1])
    return read


#: ``FixInsert``'s keywords and their readers (None: read by :func:`parse_insert` itself).
_COMMON: dict[str, Callable | None] = {
    "distributiontemplate": None, "set_property": None,
    "maxattempt": _int("maxattempt"), "nparticles": _count, "mass": _count,
    "massrate": _rate, "particlerate": _rate, "insert_every_time": _every,
    "insert_every": _every, "every": _every, "start": _start,
    "overlapcheck": _flag("overlapcheck"), "all_in": _flag("all_in"),
    "random_distribute": _flag("exact", "exact", "uncorrelated"),
    "verbose": _flag("verbose"), "compress_tags": None, "vel": _vel,
    "omega": _omega, "orientation": _orientation,
}


# --------------------------------------------------------------------------- the region's words
def _region(s: InsertSettings, word: str, error, regions) -> None:
    if word not in regions:
        raise error("region ID does not exist")
    s.region = word


def _volumefraction(s: InsertSettings, word: str, error, regions) -> None:
    s.volumefraction = atof(word)
    if not 0.0 <= s.volumefraction <= 1.0:
        raise error("Invalid volumefraction")


def _particles(s: InsertSettings, word: str, error, regions) -> None:
    s.ntotal_region = atoi(word)
    if s.ntotal_region <= 0:
        raise error("'ntotal_region' > 0 required")


def _mass(s: InsertSettings, word: str, error, regions) -> None:
    s.masstotal_region = atof(word)
    if s.masstotal_region <= 0.0:
        raise error("'masstotal_region' > 0 required")


def _ntry(s: InsertSettings, word: str, error, regions) -> None:
    s.ntry_mc = atoi(word)
    if s.ntry_mc < 1000:
        raise error("ntry_mc must be > 1000")


def _region_flag(name: str) -> Callable:
    def read(s: InsertSettings, word: str, error, regions) -> None:
        if word not in ("yes", "no"):
            key = "warn_region" if name == "warn_region" else "check_dist_from_subdomain_border"
            raise error(f"expecting 'yes' or 'no' after '{key}'")
        setattr(s, name, word == "yes")
    return read


#: ``FixInsertPack``'s keywords (insert/rate/region has the same and no more).
_REGION: dict[str, Callable] = {
    "region": _region, "volumefraction_region": _volumefraction,
    "particles_in_region": _particles, "mass_in_region": _mass, "ntry_mc": _ntry,
    "warn_region": _region_flag("warn_region"),
    "check_dist_from_subdomain_border": _region_flag("check_border"),
}


# --------------------------------------------------------------------------- insert/stream's words
def _stream_words(cmd: Command, s: InsertSettings, words: tuple[str, ...],
                  error: Callable[[str], ParseError], fixes: Mapping[str, str],
                  dt: float | None) -> None:
    """``FixInsertStream``'s constructor: its keywords, each with one value."""
    for k in range(0, len(words), 2):
        key = words[k]
        if key not in ("insertion_face", "extrude_length", "duration", "duration_time",
                       "parallel", "ntry_mc", "save_template"):
            raise error("unknown keyword or wrong keyword order")
        if k + 2 > len(words):
            raise error("not enough arguments")
        word = words[k + 1]
        if key == "insertion_face":
            if word not in fixes:
                raise error("Could not find fix mesh/surface id you provided")
            if not fixes[word].startswith("mesh"):
                raise error("The fix belonging to the id you provided is not of type mesh")
            s.insertion_face = word
        elif key == "extrude_length":
            s.extrude_length = atof(word)
            if s.extrude_length < 0.0:
                raise error("invalid extrude_length")
        elif key in ("duration", "duration_time"):
            if key == "duration_time" and dt is None:
                raise cmd.unsupported(f"fix insert/stream duration_time before the timestep "
                                      f"command is {SUBSET} (LIGGGHTS divides by its default "
                                      "time step): set the timestep first")
            s.duration = int_cast(atof(word) / dt) if key == "duration_time" else atoi(word)
            if s.duration < 1:
                raise error("'duration' can not be < 1")
        elif key in ("parallel", "save_template"):
            if word not in ("yes", "no"):
                raise error(f"expecting 'yes' or 'no' for '{key}'")
            if key == "save_template" and word == "yes":
                raise cmd.unsupported(f"fix insert/stream save_template yes is {SUBSET} (it "
                                      "keeps each atom's template in a fix property/atom)")
            s.parallel = s.parallel if key == "save_template" else word == "yes"
        else:
            _ntry(s, word, error, None)
