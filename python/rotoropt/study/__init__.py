"""rotoropt.study: design studies of a case on a Dask cluster (docs/studies.md).

    python3 -m rotoropt.study STUDY.toml --out DIR [--scheduler ADDRESS] [--workers N] [--resume]

A study file names a case and what to do with it. Only `kind = "sweep"` is built: the points of
`rotoropt sweep` (docs/sweep.md), each analysed by rotoropt._core.SweepPoints on a Dask worker,
committed to DIR/study.sqlite as each task ends, then DIR/results.csv, the command's sweep.csv byte
for byte. `distributed` is imported only when a study runs.
"""
from rotoropt.study.spec import StudyInputError, Study, load_study
from rotoropt.study.run import main, run_study

__all__ = ["StudyInputError", "Study", "load_study", "main", "run_study"]
