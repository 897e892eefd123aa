"""Runs: the `Experiment` records joining the experiment builders and their analysis
(`registry`: `run_experiment`, `reanalyze`)."""
