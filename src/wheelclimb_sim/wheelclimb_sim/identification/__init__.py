"""Identification of the rig's unknown parameters from its measured responses (issue 18)."""
