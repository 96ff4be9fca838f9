"""Layer 1, the contact laws: pure per-contact NumPy functions named by LIGGGHTS keyword.

Nothing here knows a particle, a wall or a script: a law maps arrays of contacts to forces,
torques and updated histories. Imports only the foundations :mod:`epsd3.errors` and
:mod:`epsd3.validate`.
"""
