"""Figures (plots) and animations (animation) of a Run."""
