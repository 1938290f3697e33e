"""Gaussian-process latent variable models: the sparse GP-LVM and CGPLVM (thesis §3.g–3.m)."""
