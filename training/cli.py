"""Command line of the training package: `python -m training <command> [options]`.

Each command runs on one frozen config (``TrainRunConfig``, ``ExportConfig``, ...). Its options
are listed here once, each naming the config field it sets by a dotted path ("train.steps" is
``config.train.steps``); the parser is generated from that table, and the options given on the
command line are applied to the command's default config by ``dataclasses.replace``. An option
left out leaves the config's default, so a default lives in its dataclass alone.
"""
from __future__ import annotations

import argparse
import dataclasses
import pathlib
from collections.abc import Callable, Sequence
from typing import Any

SEXES = ("female", "male")


@dataclasses.dataclass(frozen=True)
class Option:
    """One command-line option and the config field it sets.

    field: "" for an option that only picks the command's base config (``Command.base``).
    type: parses the option's text; None makes it a switch that sets ``switch``.
    convert: turns the parsed value into the field's value (units, say).
    """

    flag: str
    field: str
    help: str | None = None
    type: Callable[[str], Any] | None = str
    choices: tuple[str, ...] | None = None
    required: bool = False
    switch: Any = True
    convert: Callable[[Any], Any] | None = None

    @property
    def dest(self) -> str:
        return self.flag.lstrip("-").replace("-", "_")


@dataclasses.dataclass(frozen=True)
class Command:
    """A subcommand: its options, its default config and what it runs.

    base: the config the options are applied to (it may depend on the parsed options, as
    ``train --quick`` does). resolve: a last step on the config with the options applied,
    for defaults that need more than the config itself (a file's content, say).
    """

    name: str
    help: str
    options: tuple[Option, ...]
    base: Callable[[argparse.Namespace], Any]
    run: Callable[[Any], object]
    resolve: Callable[[Any, argparse.Namespace], Any] = lambda config, _args: config


def replace_field(config: Any, path: str, value: Any) -> Any:
    """``config`` with the field at a dotted path replaced (nested configs are replaced too)."""
    head, _, rest = path.partition(".")
    if rest:
        value = replace_field(getattr(config, head), rest, value)
    return dataclasses.replace(config, **{head: value})


def apply_options(config: Any, options: Sequence[Option], args: argparse.Namespace) -> Any:
    """The config with every option that was given applied."""
    for option in options:
        value = getattr(args, option.dest)
        if option.field and value is not None:
            config = replace_field(config, option.field, option.convert(value) if option.convert else value)
    return config


def add_options(parser: argparse.ArgumentParser, options: Sequence[Option]) -> None:
    for option in options:
        if option.type is None:
            parser.add_argument(option.flag, dest=option.dest, action="store_const", const=option.switch,
                                default=None, help=option.help)
        else:
            parser.add_argument(option.flag, dest=option.dest, type=option.type, choices=option.choices,
                                required=option.required, default=None, help=option.help)


# --- the commands' runs and defaults (imports inside: `--help` needs no torch) ---------------

def _checkpoint(given: pathlib.Path | None, sex: str) -> pathlib.Path:
    """The checkpoint to read: the one given, else this machine's last build stage that has one
    (runs/<sex>-shaped/best.pt, then runs/<sex>/best.pt), else the committed
    training/weights/<sex>.pt (so a fresh clone can evaluate and export)."""
    from training.pipeline.build import BuildConfig, final_run

    if given is not None:
        return given
    stages = [final_run(BuildConfig(), sex), final_run(dataclasses.replace(BuildConfig(), measurement_blendshapes=False), sex)]
    runs = [stage / "best.pt" for stage in stages if (stage / "best.pt").exists()]
    return runs[0] if runs else pathlib.Path("training/weights") / f"{sex}.pt"


def _with_checkpoint(config: Any, args: argparse.Namespace) -> Any:
    return dataclasses.replace(config, checkpoint=_checkpoint(args.checkpoint, config.sex))


def _data_report_base(_args: argparse.Namespace) -> Any:
    from training.data.report import DataReportConfig

    return DataReportConfig()


def _data_report(config: Any) -> object:
    from training.data.report import run_data_report

    return run_data_report(config)


def _train_base(args: argparse.Namespace) -> Any:
    from training.model.train import TrainRunConfig, quick_run

    return quick_run() if args.quick else TrainRunConfig()


def _train_resolve(config: Any, args: argparse.Namespace) -> Any:
    from training.model.train import inherited_subjects

    if config.init is not None and args.subjects is None:
        # A fine-tune continues on its checkpoint's data unless told otherwise (the default
        # data set is the small one: a fine-tune of the N = 100 weights would quietly move to
        # N = 40 subjects that the weights never saw).
        config = replace_field(config, "data.subjects", inherited_subjects(config.init))
    return config


def _train(config: Any) -> object:
    from training.model.train import run

    return run(config)


def _evaluate_base(_args: argparse.Namespace) -> Any:
    from training.evaluation.report import EvaluateConfig

    return EvaluateConfig()


def _evaluate(config: Any) -> object:
    from training.evaluation.report import evaluate

    return evaluate(config)


def _export_base(_args: argparse.Namespace) -> Any:
    from training.export.run import ExportConfig

    return ExportConfig()


def _export(config: Any) -> object:
    from training.export.run import export

    return export(config)


def _bench_base(_args: argparse.Namespace) -> Any:
    from training.export.run import BenchConfig

    return BenchConfig()


def _bench(config: Any) -> object:
    from training.export.run import bench_decoder

    return bench_decoder(config)


def _fit_benchmark_base(_args: argparse.Namespace) -> Any:
    from training.benchmark.fit_benchmark import FitBenchmarkConfig

    return FitBenchmarkConfig()


def _fit_benchmark(config: Any) -> object:
    from training.benchmark.fit_benchmark import run_fit_benchmark

    return run_fit_benchmark(config)


def _scan_benchmark_base(_args: argparse.Namespace) -> Any:
    from training.benchmark.scan_benchmark import ScanBenchmarkConfig

    return ScanBenchmarkConfig()


def _scan_benchmark(config: Any) -> object:
    from training.benchmark.scan_benchmark import run_scan_benchmark

    return run_scan_benchmark(config)


def _densities(text: str) -> Any:
    from training.benchmark.scan_benchmark import densities_option

    return densities_option(text)


def _build_base(_args: argparse.Namespace) -> Any:
    from training.pipeline.build import BuildConfig

    return BuildConfig()


def _build(config: Any) -> object:
    from training.pipeline.build import build

    return build(config)


_path = pathlib.Path
_CHECKPOINT_HELP = "default: runs/<sex>-shaped/best.pt, else runs/<sex>/best.pt, else training/weights/<sex>.pt"
_BARLOW = Option("--barlow-correlation", "loss.barlow_correlation", choices=("standardized", "raw"),
                 help="C of Eq. 4: standardized latents (default) or raw, as the paper prints it")

COMMANDS = (
    Command("data-report", "build the layered data of one sex and measure it", (
        Option("--sex", "population.sex", choices=SEXES, required=True),
        Option("--subjects", "population.subjects", type=int),
        Option("--seed", "population.seed", type=int),
        Option("--out", "out", type=_path,
               help="the report, its figures and the measurement files export puts in the bundle"),
    ), _data_report_base, _data_report),
    Command("train", "train the autoencoder of one sex (torchrun: DDP)", (
        Option("--sex", "data.sex", choices=SEXES, required=True),
        Option("--quick", "", type=None, help="tiny CI run (8 subjects, few steps)"),
        Option("--resume", "resume", type=None, help="continue from OUT/last.pt"),
        Option("--out", "out", type=_path, help="default: runs/<sex>"),
        Option("--device", "device", help="cpu or cuda"),
        Option("--steps", "train.steps", type=int, help="override the step count"),
        Option("--subjects", "data.subjects", type=int,
               help="override the subject count (default: the data config's, or with --init that checkpoint's)"),
        Option("--threads", "threads", type=int, help="torch CPU threads per rank"),
        Option("--pair-table-gb", "data.pair_table_bytes", type=float, convert=lambda gb: int(gb * 1024**3),
               help="largest in-memory pair table of a split (data.dataset.DataConfig; larger splits are drawn on the fly)"),
        Option("--consistency-weight", "train.consistency_weight", type=float,
               help="weight of the measurement-consistency term (model.train.TrainConfig)"),
        Option("--consistency-from-step", "train.consistency_from_step", type=int),
        Option("--consistency-mixed-fraction", "train.consistency_mixed_fraction", type=float,
               help="share of the consistency codes that are mixes of two batch codes (model.train.TrainConfig)"),
        Option("--lr-decay-from-step", "train.lr_decay_from_step", type=int,
               help="lr falls linearly from this step to 10%% at the end (model.train.TrainConfig)"),
        Option("--lr", "train.lr", type=float, help="override the learning rate"),
        Option("--locality-weight", "train.locality_weight", type=float,
               help="weight of the measurement-locality term (model/locality.py)"),
        Option("--locality-from-step", "train.locality_from_step", type=int),
        Option("--init", "init", type=_path,
               help="start from this checkpoint's weights (fine-tuning: fresh optimizer and schedule)"),
        Option("--measurement-decorrelation", "loss.measurement_decorrelation", type=float,
               help="weight γ of L_M, the measurements' decorrelation from the learned latents (model.loss.LossConfig)"),
        Option("--measurement-blendshapes", "model.measurement_blendshapes", type=None,
               help="add the full-resolution linear measurement path (model.network.ModelConfig); "
                    "with --init it starts at zero on top of the checkpoint"),
        Option("--blendshape-lr-scale", "train.blendshape_lr_scale", type=float,
               help="lr of the measurement blendshapes as a multiple of --lr"),
        Option("--consistency-change-m", "train.consistency_change_m", type=float,
               help="L_C moves each measurement input by δ ~ U(±this), meters (model.train.TrainConfig; default 0.03)"),
        Option("--blendshape-level", "model.blendshape_level", type=int,
               help="hierarchy level the blendshapes' direction fields live on (model.network.ModelConfig; default 1)"),
        Option("--local-arm-length", "model.local_arm_length", type=None,
               help="the arm-length input acts only through its blendshape, on the arm (model.network.ModelConfig)"),
        _BARLOW,
    ), _train_base, _train, _train_resolve),
    Command("export", "write the browser bundle of a trained model", (
        Option("--sex", "sex", choices=SEXES, required=True),
        Option("--checkpoint", "checkpoint", type=_path, help=_CHECKPOINT_HELP),
        Option("--out", "out", type=_path),
        Option("--measurements", "measurements", type=_path,
               help="the data report's folder: its measurement definitions and test vectors go into the bundle"),
        Option("--weights", "weights", type=_path,
               help="also write the weights without optimizer state here (training/weights/<sex>.pt)"),
    ), _export_base, _export, _with_checkpoint),
    Command("evaluate", "measure a trained model on the test split", (
        Option("--sex", "sex", choices=SEXES, required=True),
        Option("--checkpoint", "checkpoint", type=_path, help=_CHECKPOINT_HELP),
        Option("--out", "out", type=_path),
        Option("--smoke", "smoke", type=None, help="a few samples only: checks the code path"),
    ), _evaluate_base, _evaluate, _with_checkpoint),
    Command("bench-decoder", "time the browser decoder in torch (JSON on stdout)", (
        Option("--sex", "sex", choices=SEXES),
        Option("--weights", "weights", type=_path, help="default: training/weights/<sex>.pt"),
        Option("--threads", "threads", type=int),
    ), _bench_base, _bench),
    Command("fit-benchmark", "fit the bundle, as the browser does, to scans of bodies unlike the training population", (
        Option("--sex", "sex", choices=SEXES, required=True),
        Option("--out", "out", type=_path, help="default: training/reports (the report and the page's sample scans)"),
        Option("--bundle", "bundle", type=_path, help="default: public/models/<sex>"),
        Option("--bodies", "bodies", type=int, help="bodies drawn (default 100)"),
        Option("--seed", "seed", type=int, help="the shifted population's seed"),
        Option("--page-sample", "page_sample", type=int, help="scans written for the page to fit (default 10)"),
    ), _fit_benchmark_base, _fit_benchmark),
    Command("scan-benchmark", "raw-like scans (own topology, pose, holes, strays, any frame) of bodies unlike the training population, with their truth", (
        Option("--sex", "sex", choices=SEXES, required=True),
        Option("--out", "out", type=_path, help="default: training/reports (the record and the sample folder)"),
        Option("--bundle", "bundle", type=_path, help="the rig's bundle; default: public/models/<sex>"),
        Option("--bodies", "bodies", type=int, help="bodies drawn (default 40)"),
        Option("--seed", "seed", type=int, help="the bodies' seed (default 20261225)"),
        Option("--densities", "densities", type=str, convert=_densities,
               help="vertices asked per density, comma-separated (default 20000,200000,1000000)"),
        Option("--bench-only", "bench_only", type=None, help="only the bodies the page registers"),
    ), _scan_benchmark_base, _scan_benchmark),
    Command("build", "train, evaluate and export both sexes (the committed bundle)", (
        Option("--resume", "resume", type=None, help="continue the trainings from runs/<sex>/last.pt"),
        Option("--steps", "steps", type=int),
        Option("--skip-training", "skip_training", type=None, help="evaluate and export the last stage's checkpoint only (runs/<sex>-shaped/best.pt, or runs/<sex>/best.pt with --no-measurement-blendshapes)"),
        Option("--no-measurement-blendshapes", "measurement_blendshapes", type=None, switch=False,
               help="skip the second stage (the measurement blendshapes' fine-tune) and export the first"),
        dataclasses.replace(_BARLOW, field="barlow_correlation"),
    ), _build_base, _build),
)


def parser() -> argparse.ArgumentParser:
    root = argparse.ArgumentParser(prog="python -m training", description=__doc__.split("\n\n")[0])
    commands = root.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        add_options(commands.add_parser(command.name, help=command.help), command.options)
    return root


def config_of(argv: Sequence[str]) -> tuple[Command, Any]:
    """The command a command line names and the config it runs on."""
    args = parser().parse_args(argv)
    command = next(c for c in COMMANDS if c.name == args.command)
    config = apply_options(command.base(args), command.options, args)
    return command, command.resolve(config, args)


def main(argv: Sequence[str] | None = None) -> int:
    import sys

    command, config = config_of(sys.argv[1:] if argv is None else argv)
    command.run(config)
    return 0
