"""The conformance suite: test your own rolling law (or stepper) against epsd3.

``pytest --pyargs epsd3.conformance --epsd3-impl package.module:function`` runs the test
modules of this package against your function (the pytest plugin :mod:`epsd3.conformance.plugin`,
registered through the ``pytest11`` entry point, adds the options); ``--epsd3-adapter``
names how to call it (:mod:`epsd3.conformance.adapter`). The checks and their tolerance are
:mod:`epsd3.conformance.rolling`. See ``docs/conformance.md``.
"""
