"""Layer 2, the material tables: LIGGGHTS ``fix property/global`` by name, with its checks.

One concept per module: :mod:`~epsd3.material.properties` (the registry that stores and reads
the tables), :mod:`~epsd3.material.table` (one table), :mod:`~epsd3.material.requirements`
(which tables each contact model reads), :mod:`~epsd3.material.mixing` (the effective
quantities), :mod:`~epsd3.material.checks` and :mod:`~epsd3.material.issue` (LIGGGHTS' checks
and what they report), :mod:`~epsd3.material.suggest` (the fix lines a remedy proposes) and
:mod:`~epsd3.material.liggghts_text` (the tables as LIGGGHTS text).

Imports the laws below it (which properties each law needs) and nothing above.
"""
