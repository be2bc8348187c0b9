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
    report.add_argument("--bundle", type=pathlib.Path, default=pathlib.Path("public/models"),
                        help="where the measurement definitions and test vectors go")
    train = commands.add_parser("train", help="train the autoencoder of one sex (torchrun: DDP)")
    train.add_argument("--sex", choices=("female", "male"), required=True)
    train.add_argument("--quick", action="store_true", help="tiny CI run (8 subjects, few steps)")
    train.add_argument("--resume", action="store_true", help="continue from OUT/last.pt")
    train.add_argument("--out", type=pathlib.Path, default=None, help="default: runs/<sex>")
    train.add_argument("--device", default="cpu", help="cpu or cuda")
    train.add_argument("--steps", type=int, default=None, help="override the step count")
    train.add_argument("--subjects", type=int, default=None, help="override the subject count")
    train.add_argument("--threads", type=int, default=None, help="torch CPU threads per rank")
    args = parser.parse_args(argv)

    if args.command == "data-report":
        from training.config import PopulationConfig
        from training.data_report import run_data_report

        run_data_report(PopulationConfig(sex=args.sex, subjects=args.subjects, seed=args.seed),
                        args.out, args.bundle)
    elif args.command == "train":
        from training.train import run

        run(args.sex, args.out or pathlib.Path("runs") / args.sex, quick=args.quick,
            resume=args.resume, device=args.device, steps=args.steps, subjects=args.subjects,
            threads=args.threads)
    return 0


if __name__ == "__main__":
    sys.exit(main())
