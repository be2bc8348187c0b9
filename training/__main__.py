"""Command line of the training package: `python -m training <command> [options]`."""
from __future__ import annotations

import argparse
import pathlib
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m training", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    report = commands.add_parser("data-report", help="build the layered data of one sex and measure it")
    report.add_argument("--sex", choices=("female", "male"), required=True)
    report.add_argument("--subjects", type=int, default=40)
    report.add_argument("--seed", type=int, default=0)
    report.add_argument("--out", type=pathlib.Path, default=pathlib.Path("training/reports"))
    args = parser.parse_args(argv)

    if args.command == "data-report":
        from training.config import PopulationConfig
        from training.data_report import run_data_report

        run_data_report(PopulationConfig(sex=args.sex, subjects=args.subjects, seed=args.seed), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
