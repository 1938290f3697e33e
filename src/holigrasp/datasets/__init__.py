"""Public datasets the thesis evaluates its metric learning and clustering on, all available offline."""
