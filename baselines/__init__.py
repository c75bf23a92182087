"""baselines: envelope features, torch classifiers and a leakage-free benchmark (issue 6; not
built yet).

Layering: baselines may import datagen and simcore.
"""
