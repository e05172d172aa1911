"""Fuzzy models of the paper: membership functions, rule bases, their generation (Sec. II-D)."""
