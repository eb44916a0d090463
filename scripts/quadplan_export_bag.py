#!/usr/bin/python3
"""Entry point of `scripts/quadplan export-bag` (see quadplan_py/export_bag.py)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from quadplan_py.export_bag import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
