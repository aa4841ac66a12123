"""Figures (matplotlib, Agg backend, imported lazily inside each plotting function)."""
