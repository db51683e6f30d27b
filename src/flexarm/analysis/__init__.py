"""flexarm.analysis."""
