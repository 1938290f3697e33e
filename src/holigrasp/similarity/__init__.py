"""What grounds a learned label: feature importance, the KL map between labels, painted parts (thesis §4.f.3–4.f.5).

Nothing here knows about affordances: the same functions serve task transforms later.
"""
