"""The declarative language: YAML with positions, pydantic models, cross-reference checks."""
