"""`python -m training <command> [options]` (the commands and their options: training/cli.py)."""
import sys

from training.cli import main

if __name__ == "__main__":
    sys.exit(main())
