"""The one base of every "the input or the parameters are wrong" error.

A stage command reports an :class:`InputError` in one line and exits 2 (``stages/_common.py``),
without importing the modules that raise them (MCAP reading, ingest, the catalogue), so that a
stage's DVC deps stay what the stage really uses.
"""


class InputError(Exception):
    """The data or the parameters given are wrong; the message names what and where."""
