"""``tasp view``: a bundle's plan as one self-contained, offline HTML page (three.js).

``run.write_view`` is the library entry; ``timeline`` samples the plan's node poses with
the planner's kinematics (world/visuals.py), ``report`` reads a simulate report to mark
each step's outcome, ``page`` writes the HTML around the vendored three.js and
``tasp_cli/data/viewer/viewer.js``.
"""
