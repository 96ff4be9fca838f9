"""Layer 5, analysis: ``epsd3 check``, the speed-accuracy trade-off, ready-made scenes and
the hysteresis of one contact. Everything here is built from the layers below.
"""
