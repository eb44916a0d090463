#!/usr/bin/python3
"""Entry point of `scripts/quadplan bench` (see quadplan_py/sweep.py and docs/benchmark.md)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from quadplan_py.sweep import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
