"""datagen: randomized simulation sweeps into labelled Parquet datasets (issue 5; not built yet).

Layering: datagen may import simcore, never baselines.
"""
