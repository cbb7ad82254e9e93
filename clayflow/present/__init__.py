"""Presentation: figures (matplotlib's object API) and reports from results objects."""
