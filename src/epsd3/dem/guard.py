"""Stop an unstable run at its first bad step, with the last good state kept.

An explicit integrator run above the critical time step of a contact mode does not
fail at once: the mode's amplitude grows by a factor per step until positions and
velocities overflow and NaNs spread through every contact. :class:`Guard` checks
after each step that no particle moved more than the smallest radius or turned more
than one radian in that step and that no position, velocity or spin is NaN or
infinite, and it keeps a copy of the state every ``every`` steps. At the first failed
check it raises :class:`~epsd3.errors.InstabilityError` naming the step, the particle
and the likely cause, with the last good copy in ``err.state`` and, unless told to keep
it in memory only, written as a checkpoint next to the run's outputs.

The file is new: it is created exclusively (``O_CREAT | O_EXCL | O_NOFOLLOW``,
:func:`~epsd3.dem.checkpoint.create_state_file`), so that it never replaces a file and never
follows a symlink planted under its name; a taken name gets ``-1``, ``-2``, ... . The
first error wins: when the file cannot be written (a read-only folder, a full disk),
the instability is still what is raised and its message adds why nothing was saved.

Neither bound is reached by a resolved simulation: moving a radius per step skips
contacts altogether (LIGGGHTS' ``check/timestep/gran`` calls ``v dt > R_min`` "way too
large"), and a turn of a radian per step cannot be integrated by velocity Verlet.
The check costs four passes over the particles' vectors per step (``|v|``, ``|omega|``,
``|x|`` and one reduction to their three maxima); the copy, one pass over the state every
``every`` steps.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from epsd3.dem.checkpoint import create_state_file, state_arrays
from epsd3.dem.contacts import coincident_centres
from epsd3.errors import InstabilityError

if TYPE_CHECKING:
    from epsd3.dem.simulation import Simulation

__all__ = ["LAST_GOOD", "MAX_TURN", "Guard"]

#: Largest rotation per step in rad that a guarded run accepts.
MAX_TURN = 1.0
#: Name stem of the last good state written into a folder: ``epsd3-last-good-STEP.npz``.
LAST_GOOD = "epsd3-last-good"


class Guard:
    """Watches a :class:`~epsd3.dem.simulation.Simulation` step by step (see the module notes).

    Parameters
    ----------
    sim : Simulation
    every : int, default 100
        Steps between copies of the state (the last good state is at most this old).
    path : str, os.PathLike or None, default "."
        Where the last good state is written when the run fails: into a folder (an
        existing directory) as ``epsd3-last-good-STEP.npz``; any other path is the file
        name. The file is always new (a taken name gets ``-1``, ``-2``, ... before its
        suffix). None writes nothing: the state is only in the error's ``state``.
    """

    def __init__(self, sim: Simulation, *, every: int = 100,
                 path: str | os.PathLike[str] | None = ".") -> None:
        self.sim = sim
        self.every = int(every)
        self.path = None if path is None else Path(path)
        self._size()
        self._good: dict[str, np.ndarray] | None = None
        self._good_step: int | None = None
        self.keep()

    def _size(self) -> None:
        """The smallest moving radius and the buffers, for the particles there are now."""
        sim = self.sim
        moving = sim.particles.radius[sim.group]
        self._r_min = float(moving.min()) if moving.size else np.inf
        # |v|, |omega| and |x|, reused every step: their maxima in one reduction
        self._abs = np.empty((3, *sim.particles.v.shape))

    def keep(self) -> None:
        """Copy the current state as the last good one."""
        self._good = state_arrays(self.sim, copy=True)
        self._good_step = self.sim.step_count

    def check(self) -> None:
        """Raise :class:`~epsd3.errors.InstabilityError` if the last step went wrong."""
        sim = self.sim
        p, dt = sim.particles, sim.dt
        buf = self._abs
        if buf.shape[1:] != p.v.shape:  # particles were added (Simulation.add_particles)
            self._size()
            buf = self._abs
        np.abs(p.v, buf[0])
        np.abs(p.omega, buf[1])
        np.abs(p.x, buf[2])
        # NaN propagates into each maximum, and max |x| is inf or NaN exactly where some
        # position is not finite
        v_max, w_max, x_max = np.maximum.reduce(buf, axis=(1, 2), initial=0.0).tolist()
        # each comparison is False for NaN
        if v_max * dt <= self._r_min and w_max * dt <= MAX_TURN and x_max < np.inf:
            if sim.step_count - self._good_step >= self.every:
                self.keep()
            return
        self._fail(v_max, w_max)

    def _diagnosis(self, v_max: float, w_max: float) -> tuple[int, str]:
        """The particle to blame and what happened to it, with the likely cause."""
        sim = self.sim
        p, dt = sim.particles, sim.dt
        unstable = (f"The explicit integration is unstable: the time step {dt:g} s is most "
                    f"likely above the critical time step of a contact mode (stiffness, "
                    f"damping or rolling stiffness too high for it); run `epsd3 check` on "
                    f"the script or epsd3.dem.stability.advise on the scene, and reduce the time "
                    f"step")
        state = np.concatenate([p.x, p.v, p.omega, p.force, p.torque])
        bad = ~np.isfinite(state).all(axis=0)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            coincident = coincident_centres(p, sim.pairs.i, sim.pairs.j)
            if coincident is not None:  # not the time step: 0/0 in the contact normal
                return coincident
            return k, (f"particle {k} (id {int(p.id[k])}) has a non-finite state (x "
                       f"{p.x[:, k].tolist()}, v {p.v[:, k].tolist()}, omega "
                       f"{p.omega[:, k].tolist()}). {unstable}")
        if v_max * dt > self._r_min:
            k = int(np.argmax(np.abs(p.v).max(axis=0)))
            return k, (f"particle {k} (id {int(p.id[k])}) moved "
                       f"{np.abs(p.v[:, k]).max() * dt:.3g} m in one step (speed "
                       f"{np.sqrt(p.v[:, k] @ p.v[:, k]):.3g} m/s), more than the smallest "
                       f"radius {self._r_min:.3g} m. {unstable}")
        k = int(np.argmax(np.abs(p.omega).max(axis=0)))
        return k, (f"particle {k} (id {int(p.id[k])}) turned "
                   f"{np.abs(p.omega[:, k]).max() * dt:.3g} rad in one step (omega "
                   f"{np.sqrt(p.omega[:, k] @ p.omega[:, k]):.3g} rad/s), more than "
                   f"{MAX_TURN:g} rad. {unstable}")

    def _save(self) -> tuple[str | None, str]:
        """Write the last good state if told to: the file written (or None) and what the
        message says about it. A failed write is reported, never raised."""
        done = f"the last good state (step {self._good_step})"
        kept = "as `state` of this error (epsd3.dem.checkpoint.restore_state)"
        if self.path is None:
            return None, f"{done} is kept in memory only, {kept}"
        target = self.path
        if target.is_dir():
            target = target / f"{LAST_GOOD}-{self._good_step}.npz"
        try:
            saved = create_state_file(self._good, target)
        except OSError as exc:
            return None, (f"{done} could not be saved to {target} ({exc.strerror or exc}); "
                          f"it is kept in memory, {kept}")
        return str(saved), f"{done} is saved to {saved} (epsd3.dem.checkpoint.load_checkpoint)"

    def _fail(self, v_max: float, w_max: float) -> None:
        k, what = self._diagnosis(v_max, w_max)
        saved, where = self._save()
        raise InstabilityError(f"step {self.sim.step_count}: {what}; {where}.",
                               step=self.sim.step_count, particle=k,
                               last_good_step=self._good_step, path=saved, state=self._good)
