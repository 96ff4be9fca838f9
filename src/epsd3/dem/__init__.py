"""Layer 3, the DEM stepper: particles, walls, fixes, neighbor lists, the contact model
composed from the laws, ``nve/sphere``, the run guard, checkpoints and the stability modes.
"""
