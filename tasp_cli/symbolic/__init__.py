"""The task level: manifests and problems compiled to PDDL and solved with a classical planner.

Modules, one job each: ``abstraction`` (facts from geometry), ``compile`` (manifest and
problem -> task model), ``ir`` (the task model and its semantics), ``obstruction``
(obstruction facts and their encoding), ``pddl`` (PDDL text and unified-planning problems),
``solve`` (engines), ``analysis`` (shortening, reasons for no plan), ``results`` and
``task`` (``TaskProblem``, the public API). Nothing here imports PyBullet; unified-planning
is imported only where a unified-planning object is asked for.
"""
