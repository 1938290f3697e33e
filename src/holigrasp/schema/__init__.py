"""The ``params.yaml`` schema, one module per stage section.

A stage imports only its own section's module and validates only that section
(:func:`holigrasp.schema.base.load_sections`), so its ``dvc.yaml`` deps name just that module:
editing another stage's schema never reruns it. :mod:`holigrasp.params` assembles the whole file.
"""
