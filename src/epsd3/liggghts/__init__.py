"""Layer 4, LIGGGHTS scripts: the input front end, the grammar, variables and formulas,
dumps and the script runner that drives the stepper below it.
"""
