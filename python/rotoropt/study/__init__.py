"""rotoropt.study: design studies of a case on a Dask cluster (docs/studies.md).

    python3 -m rotoropt.study STUDY.toml --out DIR [--scheduler ADDRESS] [--workers N] [--resume]

A study file names a case and what to do with it (`kind`): a sweep (the points of `rotoropt sweep`,
docs/sweep.md), a multi-start optimization or a Monte Carlo of the section properties. Its units run
as tasks on Dask workers, each task committed to DIR/study.sqlite as it ends, then DIR/results.csv
and DIR/study.json. `distributed` is imported only when a study runs.
"""
from rotoropt.study.spec import StudyInputError, Study, load_study
from rotoropt.study.run import main, run_study

__all__ = ["StudyInputError", "Study", "load_study", "main", "run_study"]
