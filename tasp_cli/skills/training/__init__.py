"""Scripts that produce the shipped learned skills' weights (run once, results committed)."""
