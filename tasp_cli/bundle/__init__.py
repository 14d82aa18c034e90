"""The executable plan bundle: the plan as plain, versioned data, with its writer and reader.

``refine`` produces a bundle and ``simulate`` consumes it; neither imports the other.
"""
