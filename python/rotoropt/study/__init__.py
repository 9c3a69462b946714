"""rotoropt.study: design studies on a Dask cluster — see docs/studies.md (to come)."""
