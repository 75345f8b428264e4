"""Studies: parameter sweeps on any executor, their TOML spaces and tables."""
