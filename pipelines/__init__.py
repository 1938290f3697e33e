"""Prefect flows around the DVC pipeline: ``retrain`` (scheduled retraining) and its deployment (``make serve``)."""
