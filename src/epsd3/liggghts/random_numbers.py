"""LIGGGHTS' two random-number generators, number for number.

Every LIGGGHTS 3.8.0 command that draws random numbers uses one of two generators, and a scene
started from such a command is LIGGGHTS' scene only if epsd3 draws the same doubles in the same
order:

- :class:`ParkMiller` is ``RanPark`` (``src/random_park.cpp``): the Park-Miller "minimal
  standard" multiplicative congruential generator (multiplier 16807, modulus 2**31 - 1, Schrage's
  factorisation), with :meth:`ParkMiller.reset_from` re-seeding it from a seed and a point
  (Jenkins' one-at-a-time hash of their bytes). ``displace_atoms random``, ``set type/fraction``,
  ``velocity create``, ``create_atoms random`` and the insertion fixes use it.
- :class:`Marsaglia` is ``RanMars`` (``src/random_mars.cpp``): Marsaglia and Zaman's subtractive
  lagged-Fibonacci generator with a Weyl sequence (97 lags). The ``random()`` and ``normal()``
  functions of variables use it.

Both return ``gaussian()`` numbers by the polar (Marsaglia) method, two at a time, the second
kept for the next call. The generators are scalar Python: they draw one number per call, as
LIGGGHTS does, for the few thousand draws a script's setup makes.
"""

from __future__ import annotations

import math
import struct
from abc import ABC, abstractmethod

import numpy as np

__all__ = ["PARK_MILLER_SCALE", "Marsaglia", "ParkMiller"]

_IA = 16807
_IM = 2147483647
_AM = 1.0 / _IM
_IQ = 127773
_IR = 2836
_UINT = 0xFFFFFFFF
#: ``RanPark``'s ``AM``: a uniform number is this times the generator's state.
PARK_MILLER_SCALE = _AM


def _polar_pair(uniform) -> tuple[float, float]:
    """Two normal deviates by the polar method, ``(first, second)`` as LIGGGHTS keeps them."""
    while True:
        v1 = 2.0 * uniform() - 1.0
        v2 = 2.0 * uniform() - 1.0
        rsq = v1 * v1 + v2 * v2
        if rsq < 1.0 and rsq != 0.0:
            break
    fac = math.sqrt(-2.0 * math.log(rsq) / rsq)
    return v2 * fac, v1 * fac


class _Gaussian(ABC):
    """The shared ``gaussian()`` of both generators (the second deviate kept)."""

    def __init__(self) -> None:
        self._second: float | None = None

    @abstractmethod
    def uniform(self) -> float:
        """The next uniform number."""

    def gaussian(self) -> float:
        """A standard normal deviate (mean 0, variance 1)."""
        if self._second is not None:
            value, self._second = self._second, None
            return value
        first, self._second = _polar_pair(self.uniform)
        return first


class ParkMiller(_Gaussian):
    """LIGGGHTS' ``RanPark`` generator.

    Parameters
    ----------
    seed : int
        The state, 1 <= seed <= 2**31 - 2 (LIGGGHTS' ``Invalid seed for Park random #
        generator`` otherwise). The script-level checks (a prime above 10000) are the grammar's
        (:mod:`epsd3.liggghts.grammar.seeds`).
    """

    def __init__(self, seed: int) -> None:
        super().__init__()
        if not 0 < seed < _IM:
            raise ValueError(f"Invalid seed for Park random # generator: {seed}")
        self.seed = int(seed)

    def uniform(self) -> float:
        """The next number in (0, 1)."""
        k = self.seed // _IQ
        seed = _IA * (self.seed - k * _IQ) - _IR * k
        if seed < 0:
            seed += _IM
        self.seed = seed
        return _AM * seed

    def reset(self, seed: int) -> None:
        """Restart from ``seed`` (``RanPark::reset(int)``), dropping a kept gaussian."""
        if seed <= 0:
            raise ValueError(f"Invalid seed for Park random # generator: {seed}")
        self.seed = int(seed)
        self._second = None

    def uniforms(self, n: int) -> np.ndarray:
        """The next ``n`` numbers of :meth:`uniform` at once, as a float64 array.

        The same numbers in the same order: the k-th state is ``16807**k * seed mod
        (2**31 - 1)``, computed exactly in int64 (each factor is below 2**31), and each number
        is ``AM * state`` as in ``uniform``. For the many draws of a Monte Carlo volume.
        """
        if n <= 0:
            return np.zeros(0)
        states = self.next_states(n)
        self.seed = int(states[-1])
        return states.astype(np.float64) * _AM

    def next_states(self, n: int) -> np.ndarray:
        """The states after each of the next ``n`` draws (int64, shape (n,)), without
        drawing them: the k-th is ``16807**k * seed mod (2**31 - 1)``, exact in int64 (each
        factor is below 2**31); the k-th number is ``AM`` times it."""
        powers = np.empty(n, dtype=np.int64)
        powers[0] = _IA
        filled = 1
        while filled < n:  # powers[j] = 16807**(j + 1) mod IM, doubling the filled part
            take = min(filled, n - filled)
            powers[filled:filled + take] = powers[:take] * powers[filled - 1] % _IM
            filled += take
        return powers * self.seed % _IM

    def skip(self, n: int) -> None:
        """Advance the state by ``n`` draws of :meth:`uniform` without making them."""
        self.seed = self.seed * pow(_IA, n, _IM) % _IM

    def reset_from(self, base: int, point: tuple[float, float, float]) -> None:
        """Re-seed from a seed and a point, as ``RanPark::reset(int ibase, double *coord)``.

        The bytes of the C ``int`` ``base`` and of the three doubles of ``point`` (little
        endian, as on the x86 machines LIGGGHTS runs on) go through Jenkins' one-at-a-time hash,
        each byte added as a *signed* char; the seed keeps the low 27 bits of the hash (LIGGGHTS'
        mask is ``0x7ffffff``, although its comment says 31), 0 becomes 1, and five numbers are
        drawn to warm the generator up.

        Parameters
        ----------
        base : int
            The command's seed.
        point : tuple of float
            The atom's coordinates (m).
        """
        data = struct.pack("<i3d", base, *point)
        hash_ = 0
        for byte in data:
            hash_ = (hash_ + (byte - 256 if byte > 127 else byte)) & _UINT
            hash_ = (hash_ + (hash_ << 10)) & _UINT
            hash_ ^= hash_ >> 6
        hash_ = (hash_ + (hash_ << 3)) & _UINT
        hash_ ^= hash_ >> 11
        hash_ = (hash_ + (hash_ << 15)) & _UINT
        self.seed = (hash_ & 0x7FFFFFF) or 1
        for _ in range(5):
            self.uniform()
        self._second = None


class Marsaglia(_Gaussian):
    """LIGGGHTS' ``RanMars`` generator.

    Parameters
    ----------
    seed : int
        1 <= seed <= 900,000,000 (LIGGGHTS' ``Invalid seed for Marsaglia random # generator``
        otherwise).
    """

    def __init__(self, seed: int) -> None:
        super().__init__()
        if seed <= 0 or seed > 900000000:
            raise ValueError(f"Invalid seed for Marsaglia random # generator: {seed}")
        ij, kl = divmod(seed - 1, 30082)
        i = (ij // 177) % 177 + 2
        j = ij % 177 + 2
        k = (kl // 169) % 178 + 1
        lag = kl % 169
        table = [0.0] * 98
        for slot in range(1, 98):
            s = 0.0
            t = 0.5
            for _ in range(24):
                m = ((i * j) % 179) * k % 179
                i, j, k = j, k, m
                lag = (53 * lag + 1) % 169
                if (lag * m) % 64 >= 32:
                    s += t
                t *= 0.5
            table[slot] = s
        self._u = table
        self._c = 362436.0 / 16777216.0
        self._cd = 7654321.0 / 16777216.0
        self._cm = 16777213.0 / 16777216.0
        self._i97 = 97
        self._j97 = 33
        self.uniform()

    def uniform(self) -> float:
        """The next number in [0, 1)."""
        u = self._u
        uni = u[self._i97] - u[self._j97]
        if uni < 0.0:
            uni += 1.0
        u[self._i97] = uni
        self._i97 = self._i97 - 1 or 97
        self._j97 = self._j97 - 1 or 97
        self._c -= self._cd
        if self._c < 0.0:
            self._c += self._cm
        uni -= self._c
        if uni < 0.0:
            uni += 1.0
        return uni
