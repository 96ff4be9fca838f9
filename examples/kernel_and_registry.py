"""First steps: a property table from a LIGGGHTS deck, then one kernel call.

Run: python examples/kernel_and_registry.py
"""

import numpy as np

import epsd3

# 1. The property/global lines of a LIGGGHTS input script (other commands are ignored).
deck = """
create_box 2 domain
fix m1 all property/global youngsModulus peratomtype 1e7 2e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.6 0.7 0.7 0.8
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.3
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.15 0.15 0.2
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.5 0.5 0.7
fix m7 all property/global rollingStiffness scalar 2.25
"""
reg = epsd3.PropertyRegistry.from_liggghts(deck)
reg.require(["hertz", "history", "epsd3"])  # LIGGGHTS' run-init checks for these models
print("Y* per type pair [Pa]:\n", reg.youngs_effective())

# 2. Three sphere pairs: types of i and j (1-based), radii, masses, angular velocities.
itype, jtype = np.array([1, 1, 2]), np.array([1, 2, 2])
radius_i, radius_j = np.array([0.01, 0.01, 0.006]), np.array([0.01, 0.006, 0.006])
mass_i, mass_j = 2500 * 4 / 3 * np.pi * radius_i**3, 7800 * 4 / 3 * np.pi * radius_j**3
omega_i = np.array([[0.0, 1.0, 0.0], [0.0, 20.0, 0.0], [5.0, 0.0, 0.0]]).T  # (3, m) rows
omega_j = np.zeros((3, 3))
en = np.array([[0.0, 0.0, 1.0]] * 3).T  # unit normals from j to i
geo = epsd3.pair_inputs(omega_i, omega_j, radius_i, radius_j, mass_i, mass_j)

# 3. What the normal model would give (here: fixed values) and one kernel call.
kn, fn = np.full(3, 5e3), np.full(3, 0.5)
res = epsd3.epsd3(
    geo.w, en, np.zeros((3, 3)), kn, fn, geo.r_eff, geo.i_r,
    reg.gather("coefficientRollingFriction", itype, jtype),
    reg.gather("coefficientRollingViscousDamping", itype, jtype),
    k_fac=reg.rolling_stiffness(), dt=1e-5,
)
print("rolling torque on j [N m] (columns = contacts):\n", res.torque)
print("stored spring torque [N m]:\n", res.m_hist)
print("at full mobilisation:", res.capped)
