"""Gaussian-process latent variable models: the sparse GP-LVM and CGPLVM (thesis §3.g–3.m).

Importing this package enables 64-bit floats in JAX (``jax_enable_x64``: the bound needs them)
and keeps JAX on the CPU (no probing for accelerators this machine does not have).
"""

import os

os.environ.setdefault("JAX_PLATFORMS", "cpu")

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)
