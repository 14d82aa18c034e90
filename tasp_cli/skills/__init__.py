"""Simulated implementations of the skill classes (the ``sim:`` entry points of manifests)."""
