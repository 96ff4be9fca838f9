"""Layer 2, the material tables: LIGGGHTS ``fix property/global`` by name, with its checks.

Imports the laws below it (which properties each law needs) and nothing above.
"""
