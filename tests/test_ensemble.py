"""Ensembles: every replica bit-identical to its lone run, replicas that never meet, refusals.

Each replica of an :class:`~epsd3.dem.ensemble.Ensemble` is compared with the same
simulation built again and run alone, at every recorded step, bit for bit: the IEEE bit
patterns of x, v, omega, force and torque (stricter than ``np.array_equal``, which takes
-0.0 for 0.0), so no tolerance anywhere.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.analysis.scenes import material, rolling_sphere
from epsd3.dem.domain import Domain
from epsd3.dem.ensemble import Ensemble, ensemble_key
from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.ordering import LocalOrder, SortSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError, InstabilityError, TimestepWarning
from epsd3.laws.normal import hooke
from epsd3.laws.rolling import epsd3

FIELDS = ("x", "v", "omega", "force", "torque")


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.int64)


def assert_same(lone: Trajectory, replica: Trajectory) -> None:
    """Every recorded step of the replica has the lone run's bits."""
    assert np.array_equal(lone.step, replica.step)
    assert np.array_equal(lone.n_contacts, replica.n_contacts)
    for name in FIELDS:
        assert np.array_equal(_bits(getattr(lone, name)), _bits(getattr(replica, name))), name


def check(build: Callable[..., Simulation], params: list[dict], steps: int,
          record_every: int = 1) -> tuple[list[Simulation], list[Simulation]]:
    """Run each parameter set alone and all in one ensemble; compare; return both sims."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimestepWarning)
        lone = [build(**k) for k in params]
        expected = [s.run(steps, record_every=record_every) for s in lone]
        sims = [build(**k) for k in params]
        got = Ensemble(sims).run(steps, record_every=record_every)
    assert len(got) == len(params)
    for e, g in zip(expected, got, strict=True):
        assert_same(e, g)
    for a, b in zip(lone, sims, strict=True):  # the histories written back, to the bit
        assert np.array_equal(a.pairs.i, b.pairs.i) and np.array_equal(a.pairs.j, b.pairs.j)
        assert np.array_equal(_bits(a.pairs.history), _bits(b.pairs.history))
        for wa, wb in zip(a.walls, b.walls, strict=True):
            assert np.array_equal(_bits(a.wall_history[id(wa)]), _bits(b.wall_history[id(wb)]))
            assert np.array_equal(a.wall_near[id(wa)], b.wall_near[id(wb)])
    return lone, sims


# ------------------------------------------------------------------ the kernels per contact
def _rolling_inputs(m: int, seed: int = 3) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    en = rng.normal(size=(3, m))
    en /= np.sqrt((en * en).sum(axis=0))
    return dict(w=rng.normal(size=(3, m)), en=en, m_hist=rng.normal(scale=1e-5, size=(3, m)),
                kn=rng.uniform(1e3, 1e5, m), fn=rng.uniform(-0.1, 5.0, m),
                r_eff=rng.uniform(1e-3, 1e-2, m), i_r=rng.uniform(1e-9, 1e-7, m),
                rmu=rng.uniform(0.0, 0.5, m), eta_r=rng.uniform(0.0, 1.0, m))


def test_kernels_take_per_contact_scalars() -> None:
    """``k_fac`` and ``characteristic_velocity`` per contact give each contact the bits of
    the scalar; a bad array is refused, naming it."""
    m = 40
    args = _rolling_inputs(m)
    k_fac = np.linspace(0.5, 9.0, m)
    v = np.linspace(0.1, 3.0, m)
    geo = (np.full(m, 1e-5), np.linspace(-0.5, 0.5, m), np.full(m, 5e-3), np.full(m, 1e-3),
           np.full(m, 5e6), np.full(m, np.log(0.5)))
    both = epsd3(**args, k_fac=k_fac, dt=1e-5)
    normal = hooke(*geo, characteristic_velocity=v)
    for c in (0, 17, m - 1):
        alone = epsd3(**args, k_fac=float(k_fac[c]), dt=1e-5)
        assert np.array_equal(_bits(both.torque[:, c]), _bits(alone.torque[:, c]))
        assert np.array_equal(_bits(both.m_hist[:, c]), _bits(alone.m_hist[:, c]))
        one = hooke(*geo, characteristic_velocity=float(v[c]))
        assert all(_bits(np.asarray(a[c])) == _bits(np.asarray(b[c]))
                   for a, b in zip(normal, one, strict=True))
    with pytest.raises(InputError, match="`k_fac` must be >= 0"):
        epsd3(**args, k_fac=-k_fac, dt=1e-5)
    with pytest.raises(InputError, match=r"one per contact, shape \(40,\)"):
        epsd3(**args, k_fac=k_fac[:3], dt=1e-5)
    with pytest.raises(InputError, match="characteristic_velocity"):
        hooke(*geo, characteristic_velocity=np.where(v > 1.0, np.inf, v))


# ------------------------------------------------------------------ one sphere on a plane
ROLLING = [dict(rmu=0.1), dict(rmu=0.3, eta_r=0.0), dict(rmu=0.0), dict(rolling_stiffness=5.0),
           dict(v0=0.2, g=5.0), dict(mu=0.2, eta_r=0.1), dict(rmu=0.05, rolling_stiffness=1.0)]


def test_rolling_sphere_replicas() -> None:
    """rmu (incl. 0: its contacts skip the kernel), eta_r (incl. 0: no dashpot alone, a zero
    dashpot beside damped replicas), k_fac (then per contact), v0, gravity and mu."""
    check(rolling_sphere, ROLLING, 300, record_every=7)


def test_hooke_characteristic_velocity_per_replica() -> None:
    """characteristicVelocity differs: the hooke kernel reads it per contact."""
    check(rolling_sphere, [dict(normal="hooke", characteristic_velocity=v, rmu=r)
                           for v, r in ((1.0, 0.1), (0.3, 0.2), (2.0, 0.1))], 300)


def test_float32_replicas() -> None:
    """The float32 laws per replica, k_fac in the tables' precision."""
    check(rolling_sphere, [dict(precision="float32", rolling_stiffness=k, rmu=r)
                           for k, r in ((2.25, 0.1), (4.0, 0.2))], 400)


def test_kicked_sphere_at_rest() -> None:
    """The sphere at rest kicked into spin (``rest_kick_small``): the rocking mode."""
    check(rolling_sphere, [dict(v0=0.0, omega=w, rmu=r, eta_r=e, rolling_stiffness=k)
                           for w, r, e, k in ((0.02, 0.1, 0.3, 2.25), (0.5, 0.2, 0.0, 2.25),
                                              (0.02, 0.1, 0.3, 9.0), (1.0, 0.0, 0.3, 2.25))],
          500, record_every=11)


def test_mostly_without_rolling_friction() -> None:
    """rmu = 0 in most replicas: the kernel gathers the few live contacts, as alone."""
    check(rolling_sphere, [dict(rmu=0.0), dict(rmu=0.0, eta_r=0.0), dict(rmu=0.2),
                           dict(rmu=0.0, v0=0.1)], 300, record_every=3)


@settings(max_examples=5, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([0.0, 0.05, 0.4]), st.sampled_from([0.0, 0.3]),
                          st.sampled_from([1.0, 2.25, 7.5]), st.floats(0.0, 1.0)),
                min_size=1, max_size=4))
def test_any_rolling_parameters(params: list[tuple[float, float, float, float]]) -> None:
    """Any mix of rmu, eta_r, k_fac and v0, replicas possibly equal."""
    check(rolling_sphere, [dict(rmu=r, eta_r=e, rolling_stiffness=k, v0=v)
                           for r, e, k, v in params], 100, record_every=10)


# ------------------------------------------------------------------ two spheres pressed
def pressed_pair(*, rmu: float = 0.1, spin: float = 3.0, push: float = 0.5) -> Simulation:
    """Two spheres pressed together along z, spun with a torsion component."""
    x = np.array([[0.0, 0.0005], [0.0, 0.0], [0.0, 0.0199]])
    omega = np.array([[spin, -0.5 * spin], [0.2 * spin, 0.0], [spin, -spin]])
    p = Particles.spheres(x, 0.01, density=2500.0, omega=omega)
    model = ContactModel(torsion_torque=True)
    fixes = [AddForce((0.0, 0.0, push), group=(0,)), AddForce((0.0, 0.0, -push), group=(1,))]
    return Simulation(p, material(rmu=rmu), model, dt=1e-6, fixes=fixes)


def test_pressed_pair() -> None:
    """A pair contact with torsion; the replicas differ in rmu, spin and load."""
    check(pressed_pair, [dict(), dict(rmu=0.4), dict(rmu=0.0, spin=-1.0), dict(push=2.0)],
          500, record_every=5)


# ------------------------------------------------------------------ a pile in a box
def pile(*, seed: int = 1, rmu: float = 0.3, mu: float = 0.5, n: int = 36, speed: float = 0.8,
         width: float = 0.0156, frozen: int = 0) -> Simulation:
    """Spheres thrown down into a box with walls and a domain: LIGGGHTS' order and sort."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    x = np.stack([(k % 3 + 0.5) * 0.0052, (k // 3 % 3 + 0.5) * 0.0052,
                  (k // 9 + 0.5) * 0.0052]) + rng.uniform(-2e-4, 2e-4, (3, n))
    v = rng.uniform(-0.3, 0.3, (3, n))
    v[2] -= speed
    p = Particles.spheres(x, rng.uniform(0.002, 0.0026, n), density=2500.0, v=v)
    walls = [PlaneWall("xplane", 0.0, 1), PlaneWall("xplane", width, 1),
             PlaneWall("yplane", 0.0, 1), PlaneWall("yplane", width, 1),
             PlaneWall("zplane", 0.0, 1)]
    dom = Domain.create(np.array([-0.001, -0.001, -0.001]), np.array([0.017, 0.017, 0.03]))
    return Simulation(p, material(youngs_modulus=5e6, rmu=rmu, mu=mu), ContactModel(),
                      dt=1e-5, fixes=[Gravity.liggghts(9.81, (0.0, 0.0, -1.0)), *walls],
                      integrate=np.arange(frozen, n), neighbor=NeighborSettings(skin=0.0005),
                      order=LocalOrder(n, SortSettings(every=40)), domain=dom)


def test_pile_rebuilds_and_sorts_as_alone() -> None:
    """Replicas rebuild and sort at different steps, each exactly when it would alone."""
    params = [dict(seed=1), dict(seed=2, rmu=0.0, speed=0.3), dict(seed=3, mu=0.2, speed=1.5),
              dict(seed=1, rmu=0.1)]
    lone, sims = check(pile, params, 250, record_every=3)
    builds = [s.pairs.builds for s in sims]
    assert builds == [s.pairs.builds for s in lone]
    assert len(set(builds)) > 1  # the replicas did rebuild at different steps
    for a, b in zip(lone, sims, strict=True):
        assert np.array_equal(a.order.index, b.order.index)
        assert a.order.next_sort == b.order.next_sort
    assert any(not np.array_equal(s.order.index, np.arange(s.particles.n)) for s in sims)
    assert all(s.pairs.i.size and s.pairs.history.any() for s in sims)  # pairs in contact


def test_distinct_walls_and_groups() -> None:
    """Walls that differ between replicas are kept per replica (their forces still added in
    each replica's wall order); the integrated groups differ (some spheres held still)."""
    params = [dict(seed=8), dict(seed=8, width=0.0145), dict(seed=9, frozen=9),
              dict(seed=9, width=0.0145, frozen=3)]
    check(pile, params, 120, record_every=4)
    ens = Ensemble([pile(**k) for k in params])
    assert len(ens.sim.walls) == 7  # the two side walls at x and y = width twice


def test_replicas_never_meet() -> None:
    """Two piles in the same place: no pair joins particles of different replicas, and
    adding a replica changes no bit of another."""
    ens = Ensemble([pile(seed=4), pile(seed=5, n=30)])
    ens.run(20)
    reps = ens.sim.pairs.replica_of
    assert ens.sim.pairs.i.size
    assert np.array_equal(reps[ens.sim.pairs.i], reps[ens.sim.pairs.j])
    alone = pile(seed=4)
    alone.run(20)
    assert np.array_equal(_bits(alone.particles.x), _bits(ens.sims[0].particles.x))


# ------------------------------------------------------------------ the state afterwards
def test_written_back_and_continued() -> None:
    """After the ensemble, each sims[r] holds its end state: a lone continuation
    (``setup=False``) and a later ensemble continue as the lone run does."""
    params = [dict(seed=6, speed=1.5), dict(seed=7, rmu=0.1, speed=1.5)]
    lone = [pile(**k) for k in params]
    for s in lone:
        s.run(60)
    sims = [pile(**k) for k in params]
    ens = Ensemble(sims)
    ens.run(60)
    for a, b in zip(lone, sims, strict=True):
        assert b.step_count == a.step_count == 60
        assert b.n_contacts == a.n_contacts
        assert_same(a.run(40, setup=False), b.run(40, setup=False))
    builds = [s.pairs.builds for s in sims]
    again = Ensemble(sims).run(40, setup=False)  # a new ensemble continues the replicas
    for a, g in zip(lone, again, strict=True):
        assert_same(a.run(40, setup=False), g)
    assert all(s.pairs.builds > b for s, b in zip(sims, builds, strict=True))
    sims[1].run(10, setup=False)  # one replica moves on alone, then the first ensemble runs
    lone[1].run(10, setup=False)
    with pytest.raises(InputError, match="the step count"):
        ens.run(10)
    again = Ensemble([sims[1]]).run(25)
    assert_same(lone[1].run(25), again[0])


def test_key_and_its_parts() -> None:
    """Parameters are outside the key; the time step and the model are in it."""
    a, b = rolling_sphere(rmu=0.1), rolling_sphere(rmu=0.4, v0=0.1, g=3.0)
    assert ensemble_key(a) == ensemble_key(b)
    assert hash(ensemble_key(a)) == hash(ensemble_key(b))
    assert ensemble_key(a) != ensemble_key(rolling_sphere(dt=2e-5))


# ------------------------------------------------------------------ refusals
@dataclasses.dataclass(frozen=True)
class _Insert:
    """A stand-in insertion fix (hook pre_exchange)."""

    hook: ClassVar[str] = "pre_exchange"
    next_reneighbor: int = -1

    def setup(self, sim: Simulation) -> None: ...

    def pre_exchange(self, sim: Simulation) -> None: ...


class _Grouped:
    """A stand-in post-force fix with a group but no dataclass field to regroup."""

    hook: ClassVar[str] = "post_force"
    group = (0,)

    def post_force(self, sim: Simulation) -> None: ...


def _with_fixes(sim: Simulation, fixes: list) -> Simulation:
    sim.set_fixes(fixes)
    return sim


@pytest.mark.parametrize(("make", "message"), [
    (lambda: rolling_sphere(energy=True), "replica 1 cannot be in an ensemble: it keeps the "
                                          "energy ledger"),
    (lambda: rolling_sphere(dt=2e-5), "replica 1 differs from replica 0 in the time step"),
    (lambda: rolling_sphere(model=ContactModel(rolling="epsd")),
     "replica 1 differs from replica 0 in the contact model"),
    (lambda: rolling_sphere(dimension=2), "replica 1 differs from replica 0 in the dimension"),
    (lambda: _with_fixes(rolling_sphere(), [*rolling_sphere().fixes, _Insert()]),
     "replica 1 cannot be in an ensemble: its fix _Insert inserts particles"),
    (lambda: _with_fixes(rolling_sphere(), [*rolling_sphere().fixes,
                                             AddForce(lambda sim: 0.0 * sim.particles.x)]),
     "its AddForce has a callable force"),
    (lambda: _with_fixes(rolling_sphere(), rolling_sphere().fixes[::-1]),
     "replica 1 differs from replica 0 in the fix kinds in order"),
    (lambda: _with_fixes(rolling_sphere(), [*rolling_sphere().fixes, _Grouped()]),
     "replica 1 differs from replica 0 in the fix kinds"),
])
def test_refusals(make: Callable[[], Simulation], message: str) -> None:
    with pytest.raises(InputError, match=message):
        Ensemble([rolling_sphere(), make()])


def test_refuses_periodic_box_and_shared_particles() -> None:
    p = Particles.spheres(np.array([[0.0], [0.0], [0.0098]]), 0.01, density=2500.0)
    dom = Domain.create(np.array([-1.0, -1.0, -0.1]), np.array([1.0, 1.0, 0.5]), "ppppff")
    periodic = Simulation(p, material(), ContactModel(), dt=1e-5,
                          fixes=[PlaneWall("zplane", 0.0, 1)], domain=dom)
    with pytest.raises(InputError, match=r"replica 0 cannot .* periodic or shrink-wrapped"):
        Ensemble([periodic])
    grouped = [_with_fixes(rolling_sphere(), [*rolling_sphere().fixes, _Grouped()])
               for _ in range(2)]
    with pytest.raises(InputError, match="replica 0's fix 2 \\(_Grouped\\) has a group"):
        Ensemble(grouped)
    sim = rolling_sphere()
    with pytest.raises(InputError, match="distinct simulations"):
        Ensemble([sim, sim])
    with pytest.raises(InputError, match="at least one replica"):
        Ensemble([])


def test_guard_names_the_unstable_replica() -> None:
    """A replica thrown faster than a radius per step stops the run at its first step."""
    sims = [rolling_sphere(), rolling_sphere(), rolling_sphere(v0=2e3)]
    with pytest.raises(InstabilityError, match="step 1: replica 2 went unstable") as err:
        Ensemble(sims).run(10)
    assert (err.value.step, err.value.replica, err.value.particle) == (1, 2, 0)
    piles = [pile(seed=10), pile(seed=11, speed=400.0)]  # the second flies off at once
    with pytest.raises(InstabilityError, match="replica 1 went unstable"):
        Ensemble(piles).run(30)
    assert piles[0].step_count == 0 and piles[0].pairs.builds == 0  # nothing written back
    assert_same(pile(seed=10).run(30), piles[0].run(30))
    assert Ensemble([rolling_sphere(v0=2e3)]).run(3, guard=False)[0].x.shape == (4, 3, 1)


def _bench_ensemble() -> object:
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_ensemble.py"
    spec = importlib.util.spec_from_file_location("bench_ensemble", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


@pytest.mark.parametrize("scene", ["sphere", "pile"])
def test_benchmark_runs(scene: str, capsys: pytest.CaptureFixture[str]) -> None:
    """``benchmarks/bench_ensemble.py`` prints its table (a smoke run; nothing is timed)."""
    bench = _bench_ensemble()
    assert bench.main(["--scene", scene, "--replicas", "1,3", "--steps", "5", "--lone", "2",
                       "--repeat", "1"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| ")]
    assert [r.split("|")[1].strip() for r in rows[1:]] == ["1", "3"]


def test_benchmark_pile_replicas_differ_in_rmu_only() -> None:
    """The ``--scene pile`` replicas are the settled 100-sphere pile in its five walls, each
    at its rmu of the sweep."""
    sims = _bench_ensemble().scenes(3, "pile")
    assert [s.particles.n for s in sims] == [100, 100, 100]
    assert [float(s.tables.rmu[1, 1]) for s in sims] == pytest.approx([0.05, 0.275, 0.5])
    assert all(len(s.walls) == 5 for s in sims)
    assert all(np.array_equal(s.particles.x, sims[0].particles.x) for s in sims)
