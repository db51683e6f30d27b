"""Per-link modal analysis: frequency equation, roots, normalised shapes (MODEL.md §2)."""
