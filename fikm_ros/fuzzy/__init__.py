"""Fuzzy models of the paper: membership functions, rule bases and their generation (Sec. II-C/D)."""
