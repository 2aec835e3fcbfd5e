"""Sensitivity analysis and anisotropy of a study Dataset."""
