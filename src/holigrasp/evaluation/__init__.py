"""Evaluation protocols: splits, cross-validation and scores (thesis §4.f.2)."""
