"""python3 -m rotoropt.study STUDY.toml --out DIR [--scheduler ADDRESS] [--workers N] [--resume]"""
import sys

from rotoropt.study.run import main

if __name__ == "__main__":  # not in the worker processes that multiprocessing starts
    sys.exit(main())
