"""What an insertion inserts: ``fix particletemplate/sphere`` and ``particledistribution/discrete``.

Mirrors LIGGGHTS 3.8.0's ``src/fix_template_sphere.cpp`` and
``src/fix_particledistribution_discrete.cpp`` (with ``src/probability_distribution.h``):

- a :class:`SphereTemplate` is one kind of sphere: atom type, radius, density. 3.8.0 parses
  only the ``constant`` random style for radius and density (``uniform``, ``gaussian`` and
  ``lognormal`` exist in ``probability_distribution.h`` but no keyword reaches them, and
  LIGGGHTS stops with "invalid radius random style"), so a template draws no random number:
  its two ``RanPark`` generators only carry its seed, which LIGGGHTS compares with the other
  seeds of an insertion;
- a :class:`Distribution` mixes templates by weight: ``particledistribution/discrete`` and
  ``.../massbased`` read the weights as mass fractions and turn them into number fractions,
  ``.../numberbased`` reads number fractions. At each insertion it decides how many spheres
  of each template to insert (:meth:`Distribution.randomize_list`, its own ``RanPark``) and
  lists them from the largest template to the smallest, the order in which they are placed
  and then created.

Every number is computed in LIGGGHTS' order of operations (weights, expectancies, volumes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from epsd3.cnumber import atof, atoi
from epsd3.lexer import Command
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.grammar.words import fix_error, refusal
from epsd3.liggghts.random_numbers import ParkMiller

__all__ = ["Distribution", "SphereTemplate", "parse_distribution", "parse_template"]


def _sphere_volume(radius: float) -> float:
    """``radius * radius * radius * 4.*M_PI/3.``, as the template computes it."""
    return radius * radius * radius * 4.0 * math.pi / 3.0


@dataclass(frozen=True)
class SphereTemplate:
    """``fix ID group particletemplate/sphere SEED atom_type T density constant RHO radius
    constant R``.

    Attributes
    ----------
    fix_id : str
    seed : int
        The seed of its generators (LIGGGHTS' ``random_insertion_state()``: they draw nothing).
    atom_type : int
    radius : float
        In m.
    density : float
        In kg/m^3.
    groups : tuple of str
        The fix's group and its ``additional_group`` s: an inserted sphere joins them.
    """

    fix_id: str
    seed: int
    atom_type: int
    radius: float
    density: float
    groups: tuple[str, ...]
    volume_limit: float = 1e-12

    @property
    def volume(self) -> float:
        """Volume of one sphere in m^3 (``volume_ins``, also ``volexpect()``)."""
        return _sphere_volume(self.radius)

    @property
    def mass(self) -> float:
        """Mass of one sphere in kg (``mass_ins = density_ins * volume_ins``, also
        ``massexpect()``)."""
        return self.density * self.volume


def parse_template(cmd: Command, group: str, *, regions: object, groups: object,
                   fixes: object) -> SphereTemplate:
    """Read ``fix ID group particletemplate/sphere ...`` as ``FixTemplateSphere``'s constructor.

    The words have been judged by the grammar (:mod:`epsd3.liggghts.grammar.fixes`, as
    every command is before it runs); this reads their values and checks the names they
    give against the state.

    Parameters
    ----------
    cmd : Command
        The whole ``fix`` command.
    group : str
        The fix's group.
    regions, groups, fixes : container of str
        The region IDs, group names and fix IDs defined so far.

    Raises
    ------
    LiggghtsRefusal
        Where LIGGGHTS stops on a name, with its message.
    """
    words = cmd.args
    values: dict[str, str] = {"atom_type": "1"}
    member = [group]
    i = 4
    while i < len(words):
        key, value = words[i], words[i + 1]
        if key == "region" and value not in regions:
            raise fix_error(cmd, "illegal region")
        if key == "region_variable" and value not in fixes:
            raise fix_error(cmd, "illegal region/variable fix")
        if key == "additional_group":
            if value not in groups:
                raise refusal(cmd, "Could not find additional fix group ID")
            member.append(value)
        values[key] = words[i + 2] if key in ("radius", "density") else value
        i += 3 if key in ("radius", "density") else 2
    return SphereTemplate(words[0], random_seed(cmd, words[3]), atoi(values["atom_type"]),
                          atof(values["radius"]), atof(values["density"]),
                          tuple(dict.fromkeys(member)),
                          atof(values.get("volume_limit", "1e-12")))


@dataclass
class Distribution:
    """``fix ID group particledistribution/discrete SEED N T1 W1 ... TN WN``.

    Attributes
    ----------
    fix_id : str
    group : str
        An inserted sphere joins it.
    random : ParkMiller
        Its generator (``random``), shared by every insertion that uses it.
    templates : tuple of SphereTemplate
        In the order given.
    weights : tuple of float
        Number fractions (``distweight``), normalised.
    order : tuple of int
        Template indices from the largest expected volume to the smallest (``distorder``).
    volume, mass : float
        Expected volume (m^3) and mass (kg) of one inserted sphere (``vol_expect()``,
        ``mass_expect()``).
    warnings : list of str
        What LIGGGHTS warned about at the fix (weights that do not sum to 1).
    """

    fix_id: str
    group: str
    random: ParkMiller
    templates: tuple[SphereTemplate, ...]
    weights: tuple[float, ...]
    order: tuple[int, ...]
    volume: float
    mass: float
    warnings: list[str] = field(default_factory=list)

    @property
    def max_radius(self) -> float:
        """Largest radius in m (``max_rad()``, also ``max_r_bound()``)."""
        return max(t.radius for t in self.templates)

    def max_radius_of_types(self, ntypes: int) -> float:
        """``FixInsert``'s ``maxrad``: the largest radius of a template of type 1..ntypes."""
        return max((t.radius for t in self.templates if 1 <= t.atom_type <= ntypes),
                   default=0.0)

    def randomize_list(self, ntotal: int, exact: bool) -> list[SphereTemplate]:
        """The spheres to insert at one insertion, largest template first (``randomize_list``).

        Parameters
        ----------
        ntotal : int
            Spheres wanted.
        exact : bool
            ``random_distribute exact`` (default): exactly ``ntotal``, the rounding gap
            given out by weighted draws; ``uncorrelated``: each template's count rounded by
            a draw (the total may differ).

        Returns
        -------
        list of SphereTemplate
            One entry per sphere, the templates in :attr:`order`.
        """
        n = len(self.templates)
        if not exact:
            count = [int(ntotal * w + self.random.uniform()) for w in self.weights]
        else:
            count = [int(ntotal * w) for w in self.weights]
            remainder = [ntotal * w - c for w, c in zip(self.weights, count, strict=True)]
            gap = ntotal - sum(count)
            for _ in range(gap):
                r = self.random.uniform() * gap
                j, rsum = 0, remainder[0]
                while rsum < r and j < n - 1:
                    j += 1
                    rsum += remainder[j]
                count[j] += 1
        return [self.templates[k] for k in self.order for _ in range(count[k])]


def parse_distribution(cmd: Command, group: str, templates: dict[str, SphereTemplate | None]
                       ) -> Distribution:
    """Read ``fix ID group particledistribution/discrete[/massbased|/numberbased] ...``.

    The words have been judged by the grammar (the count, the weights, a template given
    twice); this reads them and checks the templates against the state.

    Parameters
    ----------
    cmd : Command
    group : str
        The fix's group.
    templates : dict
        Every fix ID defined so far: its :class:`SphereTemplate`, or None for a fix that is
        not a ``particletemplate/sphere``.

    Raises
    ------
    LiggghtsRefusal
        Where LIGGGHTS stops on a template, with its message.
    """
    words = cmd.args
    random = ParkMiller(random_seed(cmd, words[3]))
    chosen: list[SphereTemplate] = []
    for name in words[5::2]:
        if name not in templates:
            raise fix_error(cmd, "invalid ID for fix particletemplate provided")
        template = templates[name]
        if template is None:
            raise fix_error(cmd, "fix is not of type particletemplate")
        chosen.append(template)
    n = len(chosen)
    weights = [atof(w) for w in words[6::2]]
    warnings = []
    total = _serial_sum(weights)
    if abs(total - 1.0) > 0.00001:
        warnings.append("particledistribution/discrete: sum of distribution weights != 1, "
                        "normalizing distribution")
    weights = [_divide(w, total) for w in weights]  # all 0: NaN, as in C
    if "numberbased" not in words[2]:  # mass fractions to number fractions
        weights = [_divide(w, t.mass) for w, t in zip(weights, chosen, strict=True)]
        total = _serial_sum(weights)
        weights = [_divide(w, total) for w in weights]
    for t in chosen:  # FixTemplateSphere::volexpect, as the expected volume is summed
        if t.volume < t.volume_limit:
            raise refusal(cmd, f"Fix particletemplate/sphere (id {t.fix_id}): Volume "
                               "expectancy too small. Change 'volume_limit' if you are sure "
                               "you know what you're doing")
    volume = _serial_sum([t.volume * w for t, w in zip(chosen, weights, strict=True)])
    mass = _serial_sum([t.mass * w for t, w in zip(chosen, weights, strict=True)])
    order = list(range(n))
    swapped, passes = True, n
    while swapped and passes > 0:  # LIGGGHTS' bubble sort, descending expected volume
        swapped = False
        for k in range(n - 1):
            if chosen[order[k]].volume < chosen[order[k + 1]].volume:
                order[k], order[k + 1] = order[k + 1], order[k]
                swapped = True
        passes -= 1
    return Distribution(words[0], group, random, tuple(chosen), tuple(weights), tuple(order),
                        volume, mass, warnings)


def _divide(a: float, b: float) -> float:
    """``a / b`` as C divides doubles: by zero gives +-inf or NaN, not an exception."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.float64(a) / np.float64(b))


def _serial_sum(values: list[float]) -> float:
    """``sum = 0.; sum += v`` in order, as LIGGGHTS' loops add."""
    total = 0.0
    for v in values:
        total += v
    return total
