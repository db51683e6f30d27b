"""Arm files (TOML) and the shipped presets."""

from flexarm.io.arm_file import arm_from_mapping, arm_to_mapping, dump_arm, load_arm

__all__ = ["arm_from_mapping", "arm_to_mapping", "dump_arm", "load_arm"]
