"""Analysis of the assembled arm: whole-arm linear modes (MODEL.md §4–5)."""

from flexarm.analysis.whole_arm import WholeArmModes, whole_arm_modes

__all__ = ["WholeArmModes", "whole_arm_modes"]
