"""Monte Carlo sweeps on Dask: specs, trials in child processes, the trial table and
its report."""
