"""What the scheduled retraining flow (``pipelines/retrain.py``) does, as plain functions.

:mod:`~holigrasp.retraining.inbox` takes new recordings and demonstrations into ``data/external/``
after the project's own ingest checks; :mod:`~holigrasp.retraining.dvc_runs` runs the DVC pipeline
stage by stage, keeps a record of successful runs as DVC experiments and diffs their metrics;
:mod:`~holigrasp.retraining.publish` turns the outputs into the markdown and table a run publishes.
The flow only wires these together, so they are tested without a Prefect server.
"""
