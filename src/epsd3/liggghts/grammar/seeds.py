"""LIGGGHTS' random seeds: the prime rule and the seeds a command defines.

``Random::Random`` (through ``MathExtraLiggghts::isPrime``) requires a seed > 10000 that is
prime and fits a C ``int``; :func:`seed_words` lists the seeds of the insertion fixes, which
LIGGGHTS also requires to be different.
"""

from __future__ import annotations

from epsd3.cnumber import atoi, atoll
from epsd3.lexer import Command
from epsd3.liggghts.grammar.words import (
    refusal,
)

__all__ = ["INT_MAX", "SEED_RULE", "is_prime", "random_seed", "seed_words"]


INT_MAX = 2**31 - 1


#: The first line of LIGGGHTS' message for a seed that breaks its rule.
SEED_RULE = ("Random number generation: It is required that the random seed value is > 10000 "
              "and a prime number.")


def is_prime(value: int) -> bool:
    """Trial division, as ``MathExtraLiggghts::isPrime`` (values below 2**31)."""
    if value < 4:
        return value >= 2
    if value % 2 == 0 or value % 3 == 0:
        return False
    test = 5
    while test * test <= value:
        if value % test == 0 or value % (test + 2) == 0:
            return False
        test += 6
    return True


def random_seed(cmd: Command, word: str) -> int:
    """A random seed as ``Random::Random`` reads it: an int, > 10000 and prime.

    Raises
    ------
    LiggghtsRefusal
        "Seed N is larger than INT_MAX" or LIGGGHTS' prime rule (its first line, then the
        seed used).
    """
    wide = atoll(word)
    seed = atoi(word)
    if seed != wide:
        raise refusal(cmd, f"Seed {wide} is larger than INT_MAX ({INT_MAX})")
    if seed < 10000 or not is_prime(seed):
        raise refusal(cmd, f"{SEED_RULE} The random seed used was {seed}")
    if seed >= 2147483647:  # RanPark's constructor: the prime 2**31 - 1 is its modulus
        raise refusal(cmd, "Invalid seed for Park random # generator")
    return seed


def seed_words(cmd: Command) -> list[tuple[int, str]]:
    """The random seeds a command defines, for LIGGGHTS' "all seeds different" rule.

    Returns
    -------
    list of (int, str)
        Each seed (as LIGGGHTS reads it, atoi) with the id of the fix that defines it: the
        seed of ``fix insert/*`` (after ``seed``), of ``particletemplate/*`` and of
        ``particledistribution/discrete*``. Empty for other commands and for fixes too short
        to have one. LIGGGHTS requires these to be different for one insertion fix, its
        distribution and that distribution's templates.
    """
    if cmd.name != "fix" or len(cmd.args) < 4:
        return []
    style = cmd.args[2]
    if style.startswith(("particletemplate/", "particledistribution/discrete")):
        return [(atoi(cmd.args[3]), cmd.args[0])]
    if style.startswith("insert/") and len(cmd.args) > 4 and cmd.args[3] == "seed":
        return [(atoi(cmd.args[4]), cmd.args[0])]
    return []
