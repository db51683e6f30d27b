"""Per-link modal analysis: frequency equation, roots, normalised shapes (MODEL.md §2).

Submodules: ``basis`` (stable bases, boundary-condition rows, frequency functions),
``count`` (Wittrick–Williams root count), ``roots`` (root isolation and polishing),
``frequency`` (the three as one import), ``closed_form`` (the paper's (13)–(15)),
``shapes`` (``LinkModes``), ``loads`` (``tip_loads``), ``analysis`` (``link_modes``,
``modal_analysis``), ``dimensionless`` (``beta_l`` over ``s`` and its plot,
``beta_l_map`` over ``s, mu, j, c``). No
submodule shares a name with a function, so ``flexarm.modal.link_modes`` and
``flexarm.modal.tip_loads`` are always the functions. Names are imported lazily so
that importing ``flexarm`` stays light. Every function taking a mode count takes it as
the keyword ``n_modes`` after the physical inputs.
"""

from __future__ import annotations

from flexarm._lazy import lazy_attributes
from flexarm.description.tip_load import TipLoad
from flexarm.modal.shapes import LinkModes

__all__ = [
    "LinkModes",
    "TipLoad",
    "beta_l",
    "beta_l_map",
    "count_roots_below",
    "dimensionless_groups",
    "frequency_determinant",
    "link_modes",
    "modal_analysis",
    "paper_frequency_function",
    "solve_frequency_equation",
    "tip_loads",
]

_LAZY = {
    "beta_l": "flexarm.modal.dimensionless",
    "beta_l_map": "flexarm.modal.dimensionless",
    "count_roots_below": "flexarm.modal.count",
    "dimensionless_groups": "flexarm.modal.analysis",
    "frequency_determinant": "flexarm.modal.basis",
    "link_modes": "flexarm.modal.analysis",
    "modal_analysis": "flexarm.modal.analysis",
    "paper_frequency_function": "flexarm.modal.closed_form",
    "solve_frequency_equation": "flexarm.modal.roots",
    "tip_loads": "flexarm.modal.loads",
}


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
