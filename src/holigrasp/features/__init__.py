"""Object features, one module per feature family (thesis §4.b, §4.e.1)."""
