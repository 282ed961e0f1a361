"""Search a schema preset's gains with Optuna on whole scenario runs (``auranav tune``)."""
