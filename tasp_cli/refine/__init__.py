"""Hierarchical refinement (TASP/ATAM): task plans refined step by step into CIPs,
with backtracking, blame and replanning. Imports planners and simulators lazily."""
