"""Command line of the training package: `python -m training <command> [options]`."""
from __future__ import annotations

import argparse
import pathlib
import sys


def _checkpoint(given: pathlib.Path | None, sex: str) -> pathlib.Path:
    """The checkpoint to read: the one given, else this machine's last build stage that has one
    (runs/<sex>-shaped/best.pt, then runs/<sex>/best.pt), else the committed
    training/weights/<sex>.pt (so a fresh clone can evaluate and export)."""
    import dataclasses

    from training.pipeline.build import BuildConfig, final_run

    if given is not None:
        return given
    stages = [final_run(BuildConfig(), sex), final_run(dataclasses.replace(BuildConfig(), measurement_blendshapes=False), sex)]
    runs = [stage / "best.pt" for stage in stages if (stage / "best.pt").exists()]
    return runs[0] if runs else pathlib.Path("training/weights") / f"{sex}.pt"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m training", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    report = commands.add_parser("data-report", help="build the layered data of one sex and measure it")
    report.add_argument("--sex", choices=("female", "male"), required=True)
    report.add_argument("--subjects", type=int, default=40)
    report.add_argument("--seed", type=int, default=0)
    report.add_argument("--out", type=pathlib.Path, default=pathlib.Path("training/reports"))
    train = commands.add_parser("train", help="train the autoencoder of one sex (torchrun: DDP)")
    train.add_argument("--sex", choices=("female", "male"), required=True)
    train.add_argument("--quick", action="store_true", help="tiny CI run (8 subjects, few steps)")
    train.add_argument("--resume", action="store_true", help="continue from OUT/last.pt")
    train.add_argument("--out", type=pathlib.Path, default=None, help="default: runs/<sex>")
    train.add_argument("--device", default="cpu", help="cpu or cuda")
    train.add_argument("--steps", type=int, default=None, help="override the step count")
    train.add_argument("--subjects", type=int, default=None, help="override the subject count (default: the data config's, or with --init that checkpoint's)")
    train.add_argument("--threads", type=int, default=None, help="torch CPU threads per rank")
    train.add_argument("--pair-table-gb", type=float, default=None,
                       help="largest in-memory pair table of a split (dataset.DataConfig; larger splits are drawn on the fly)")
    train.add_argument("--consistency-weight", type=float, default=None,
                       help="weight of the measurement-consistency term (train.TrainConfig)")
    train.add_argument("--consistency-from-step", type=int, default=None)
    train.add_argument("--consistency-mixed-fraction", type=float, default=None,
                       help="share of the consistency codes that are mixes of two batch codes (train.TrainConfig)")
    train.add_argument("--lr-decay-from-step", type=int, default=None,
                       help="lr falls linearly from this step to 10%% at the end (train.TrainConfig)")
    train.add_argument("--lr", type=float, default=None, help="override the learning rate")
    train.add_argument("--locality-weight", type=float, default=None,
                       help="weight of the measurement-locality term (model/locality.py)")
    train.add_argument("--locality-from-step", type=int, default=None)
    train.add_argument("--init", type=pathlib.Path, default=None,
                       help="start from this checkpoint's weights (fine-tuning: fresh optimizer and schedule)")
    export = commands.add_parser("export", help="write the browser bundle of a trained model")
    export.add_argument("--sex", choices=("female", "male"), required=True)
    export.add_argument("--checkpoint", type=pathlib.Path, default=None, help="default: runs/<sex>/best.pt, else training/weights/<sex>.pt")
    export.add_argument("--out", type=pathlib.Path, default=pathlib.Path("public/models"))
    export.add_argument("--weights", type=pathlib.Path, default=None,
                        help="also write the weights without optimizer state here (training/weights/<sex>.pt)")
    evaluate = commands.add_parser("evaluate", help="measure a trained model on the test split")
    evaluate.add_argument("--sex", choices=("female", "male"), required=True)
    evaluate.add_argument("--checkpoint", type=pathlib.Path, default=None, help="default: runs/<sex>/best.pt, else training/weights/<sex>.pt")
    evaluate.add_argument("--out", type=pathlib.Path, default=pathlib.Path("training/reports"))
    evaluate.add_argument("--smoke", action="store_true", help="a few samples only: checks the code path")
    bench = commands.add_parser("bench-decoder", help="time the browser decoder in torch (JSON on stdout)")
    bench.add_argument("--sex", choices=("female", "male"), default="female")
    bench.add_argument("--weights", type=pathlib.Path, default=None, help="default: training/weights/<sex>.pt")
    bench.add_argument("--threads", type=int, default=2)
    build = commands.add_parser("build", help="train, evaluate and export both sexes (the committed bundle)")
    build.add_argument("--resume", action="store_true", help="continue the trainings from runs/<sex>/last.pt")
    build.add_argument("--steps", type=int, default=None)
    build.add_argument("--skip-training", action="store_true", help="evaluate and export runs/<sex>/best.pt only")
    build.add_argument("--no-measurement-blendshapes", action="store_true",
                       help="skip the second stage (the measurement blendshapes' fine-tune) and export the first")
    train.add_argument("--measurement-decorrelation", type=float, default=None,
                       help="weight γ of L_M, the measurements' decorrelation from the learned latents (model.loss.LossConfig)")
    train.add_argument("--measurement-blendshapes", action="store_true",
                       help="add the full-resolution linear measurement path (model.network.ModelConfig); "
                            "with --init it starts at zero on top of the checkpoint")
    train.add_argument("--blendshape-lr-scale", type=float, default=None,
                       help="lr of the measurement blendshapes as a multiple of --lr")
    train.add_argument("--consistency-change-m", type=float, default=None,
                       help="L_C moves each measurement input by δ ~ U(±this), meters (TrainConfig; default 0.03)")
    train.add_argument("--blendshape-level", type=int, default=None,
                       help="hierarchy level the blendshapes' direction fields live on (model.network.ModelConfig; default 1)")
    train.add_argument("--local-arm-length", action="store_true",
                       help="the arm-length input acts only through its blendshape, on the arm (model.network.ModelConfig)")
    for parser_ in (train, build):
        parser_.add_argument("--barlow-correlation", choices=("standardized", "raw"), default=None,
                             help="C of Eq. 4: standardized latents (default) or raw, as the paper prints it")
    args = parser.parse_args(argv)

    if args.command == "data-report":
        from training.data.config import PopulationConfig
        from training.data.report import run_data_report

        run_data_report(PopulationConfig(sex=args.sex, subjects=args.subjects, seed=args.seed),
                        args.out)
    elif args.command == "train":
        from training.model.train import run

        run(args.sex, args.out or pathlib.Path("runs") / args.sex, quick=args.quick,
            resume=args.resume, device=args.device, steps=args.steps, subjects=args.subjects,
            threads=args.threads, consistency_weight=args.consistency_weight,
            consistency_from_step=args.consistency_from_step, lr_decay_from_step=args.lr_decay_from_step,
            barlow_correlation=args.barlow_correlation, lr=args.lr, locality_weight=args.locality_weight,
            locality_from_step=args.locality_from_step, init=args.init,
            measurement_decorrelation=args.measurement_decorrelation,
            measurement_blendshapes=args.measurement_blendshapes, blendshape_lr_scale=args.blendshape_lr_scale,
            consistency_mixed_fraction=args.consistency_mixed_fraction, blendshape_level=args.blendshape_level,
            consistency_change_m=args.consistency_change_m, local_arm_length=args.local_arm_length,
            pair_table_bytes=None if args.pair_table_gb is None else int(args.pair_table_gb * 1024**3))
    elif args.command == "evaluate":
        from training.evaluation.report import evaluate

        evaluate(args.sex, _checkpoint(args.checkpoint, args.sex), args.out,
                 smoke=args.smoke)
    elif args.command == "bench-decoder":
        from training.export.run import bench_decoder

        bench_decoder(args.sex, args.weights or pathlib.Path("training/weights") / f"{args.sex}.pt",
                      threads=args.threads)
    elif args.command == "build":
        import dataclasses

        from training.pipeline.build import BuildConfig, build

        overrides = {k: v for k, v in (("steps", args.steps), ("barlow_correlation", args.barlow_correlation),
                                       ("measurement_blendshapes", False if args.no_measurement_blendshapes else None))
                     if v is not None}
        config = dataclasses.replace(BuildConfig(), **overrides)
        build(config, resume=args.resume, train=not args.skip_training)
    elif args.command == "export":
        from training.export.run import export

        checkpoint = _checkpoint(args.checkpoint, args.sex)
        export(args.sex, checkpoint, args.out)
        if args.weights:
            from training.export.run import save_weights

            save_weights(checkpoint, args.weights)
    return 0


if __name__ == "__main__":
    sys.exit(main())
