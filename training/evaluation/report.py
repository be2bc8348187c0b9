"""``python -m training evaluate --sex S [--checkpoint P] --out DIR``: model-report-<sex>.json.

Everything is measured on the test split: its skeletons and tissues were never seen in
training (sampler.split_subjects). Distances are in millimetres over the rows of X (the skin,
then the wrap outside E). The reconstruction and fitting errors that the paper reports
(``ae_mae_mm``, ``fit_skin_mae_mm``, ``fit_skeleton_mae_mm``) are its mean absolute error,
Eq. (10): (1/3n) ||X - X'||_1, the mean of |dx|, |dy|, |dz|; the same figures as per-vertex
Euclidean distances (larger, about 1.6 x for isotropic errors) are kept beside them under
``*_euclidean_mm``. Every other distance (maxima, heatmap, motions) is per-vertex Euclidean.
"""
from __future__ import annotations

import dataclasses
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch

from training.data import body_model
from training.data.body_model import ARM_BONES, LEG_BONES
from training.data.dataset import DataConfig, TrainingData
from training.data.measurements import NAMES
from training.evaluation import figures
from training.evaluation.barlow import barlow_statistics, offdiagonal_rms_floor, offdiagonal_rms_independent, random_quadruplets
from training.evaluation.fitting import FitConfig, fit_codes
from training.evaluation.pca_baseline import fit_pca_regression
from training.model.codes import training_codes, training_layers
from training.model.edit_directions import measurement_entries, model_edit_directions
from training.model.network import latent_layout, use_sparse_products
from training.model.skin_encoder import SkinEncoderConfig, fit_skin_encoder, level_vertices, skin_encoder_for
from training.model.start_step import StartStepConfig, bundle_start_step, refine_start
from training.model.train import load_model

ARM_LENGTH_CHANGE_M = -0.038  # the paper's Fig. 11: the arm 38 mm shorter
MEASUREMENT_CHANGE_M = 0.03
DECOUPLING_SIGMAS = 2.0
DECOUPLING_CODES = 200
BARLOW_QUADRUPLETS = 512
# Subject counts at which the report gives the independent-latent reference of the off-diagonal.
BARLOW_REFERENCE_SUBJECTS = (21, 34, 59, 100, 200, 400)
REGION_BONES = {"arm": ARM_BONES, "leg": LEG_BONES, "torso": ("root", "pelvis", "spine", "clavicle", "shoulder")}


def region_rows(topology, wrap_vertices: np.ndarray) -> dict[str, np.ndarray]:
    """Rows of X (skin V, then wrap outside E) whose dominant bone lies in each region."""
    dominant = topology.vertex_bone_indices[np.arange(topology.vertex_count),
                                            topology.vertex_bone_weights.argmax(1)]
    labels = np.array([topology.bone_labels[d].split(".")[0] for d in dominant])
    row_labels = np.concatenate([labels, labels[wrap_vertices]])
    row_outside_e = np.concatenate([~topology.e_vertex_mask, np.ones(len(wrap_vertices), bool)])
    return {region: np.flatnonzero(row_outside_e & np.array([l.startswith(prefixes) for l in row_labels]))
            for region, prefixes in REGION_BONES.items()}


def training_minutes(history: list[dict]) -> float:
    """Training wall minutes of a checkpoint's validation history, summed over resumed runs
    (each run's "seconds" count from its own start; data building is not included)."""
    total, previous = 0.0, 0.0
    for entry in history:
        total += entry["seconds"] - previous if entry["seconds"] >= previous else entry["seconds"]
        previous = entry["seconds"]
    return round(total / 60, 1)


def training_stages(ckpt: dict) -> list[dict]:
    """Steps and wall minutes per training stage of a checkpoint: a fine-tune's starting
    checkpoint (``init``, one level) first, then its own run."""
    runs = ([(ckpt["init"]["step"], ckpt["init"]["history"])] if "init" in ckpt else []) + [(ckpt["step"], ckpt["history"])]
    return [{"steps": int(step), "wall_minutes": training_minutes(json.loads(history))} for step, history in runs]


def mean_absolute_error_mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Eq. (10) per sample: (S, rows, 3) twice -> (S,) mm, the mean over rows and coordinates."""
    return np.abs(a - b).mean(axis=(1, 2)) * 1e3


def euclidean_error_mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mean per-vertex Euclidean distance per sample: (S, rows, 3) twice -> (S,) mm."""
    return np.linalg.norm(a - b, axis=-1).mean(1) * 1e3


def _stats(values: np.ndarray) -> dict[str, float]:
    return {"mean": float(np.mean(values)), "std": float(np.std(values))}


def _decode(model, z: np.ndarray, chunk: int = 50) -> np.ndarray:
    with torch.no_grad():
        return np.concatenate([model.decode(torch.from_numpy(z[i:i + chunk].astype(np.float32))).numpy()
                               for i in range(0, len(z), chunk)])


def _encode(model, x: np.ndarray, m: np.ndarray, chunk: int = 50) -> np.ndarray:
    with torch.no_grad():
        return np.concatenate([model.assemble(model.encode(torch.from_numpy(x[i:i + chunk])),
                                              torch.from_numpy(m[i:i + chunk])).numpy()
                               for i in range(0, len(x), chunk)]).astype(np.float64)


@dataclasses.dataclass(frozen=True)
class EvaluateConfig:
    """The ``evaluate`` command. smoke: a few samples and fit steps, to check the code path
    (its figures mean nothing and it writes ``model-report-<sex>-smoke.json``)."""

    sex: str = "female"
    checkpoint: Path = Path("training/weights/female.pt")
    out: Path = Path("training/reports")
    seed: int = 0
    smoke: bool = False


def evaluate(config: EvaluateConfig) -> dict:
    """The model report of one sex."""
    sex, checkpoint, out, seed, smoke = config.sex, config.checkpoint, config.out, config.seed, config.smoke
    t0 = time.perf_counter()
    model, ckpt = load_model(checkpoint)
    use_sparse_products(model)  # torch eager only; the report exports nothing
    data = TrainingData(DataConfig(**ckpt["data_config"]))
    if data.config.sex != sex:
        raise ValueError(f"{checkpoint} is a {data.config.sex} model, not {sex}")
    topology = body_model.topology()
    v = data.vertex_count
    rng = np.random.default_rng(seed)
    layout = dict(latent_layout(model.config))

    # Test pairs and their codes.
    xs, ms = data.pair_table("test")
    n = xs.shape[0]
    x = xs.reshape(n * n, *xs.shape[2:])
    m = ms.reshape(n * n, -1)
    if smoke:
        x, m = x[:8], m[:8]
    codes = _encode(model, x, m)
    x_hat = _decode(model, codes)
    error = np.linalg.norm(x_hat - x, axis=-1) * 1e3  # (S, rows) mm
    per_vertex = error.mean(0)

    # Fitting to the skin alone, from the skin encoder's guess.
    train_codes, train_skins = training_codes(model, data)
    encoder_config = SkinEncoderConfig(refine_steps=3) if smoke else SkinEncoderConfig()
    encoder, encoder_summary = skin_encoder_for(model, train_skins, train_codes, encoder_config,
                                                training_layers(data))  # the bundle's
    keep = level_vertices([p.keep.numpy() for p in model.skin.pools], encoder_config.level)
    ridge_encoder = fit_skin_encoder(train_skins, train_codes, keep, encoder_config)  # before its refinement
    skins = torch.from_numpy(x[:, :v])
    with torch.no_grad():
        z_encoder = encoder(skins)
        z0_ridge = ridge_encoder(skins)
    decode_skin = lambda z: model.decode(z)[:, :v]
    # The start the fits begin from, as in the browser: the encoder's code, then the start steps.
    start_config = StartStepConfig()
    z0 = refine_start(bundle_start_step(model, train_codes, start_config), decode_skin, skins, z_encoder, start_config.steps)
    code_mean, code_sigma = (torch.from_numpy(s).float() for s in (train_codes.mean(0), train_codes.std(0)))

    def fit_figures(config: FitConfig) -> dict:
        started = time.perf_counter()
        z_fit, _, steps = fit_codes(decode_skin, z0, skins, torch.ones(len(x), v),
                                    code_mean, code_sigma, config)
        seconds = time.perf_counter() - started
        x_fit = _decode(model, z_fit.numpy())
        return {"fit_skin_mae_mm": _stats(mean_absolute_error_mm(x_fit[:, :v], x[:, :v])),
                "fit_skeleton_mae_mm": _stats(mean_absolute_error_mm(x_fit[:, v:], x[:, v:])),
                "fit_skin_euclidean_mm": _stats(euclidean_error_mm(x_fit[:, :v], x[:, :v])),
                "fit_skeleton_euclidean_mm": _stats(euclidean_error_mm(x_fit[:, v:], x[:, v:])),
                "fit_steps": _stats(steps.numpy().astype(float)), "fit_config": dataclasses.asdict(config),
                "fit_seconds_per_sample_torch": seconds / len(x)}

    fit_config = FitConfig(max_steps=3) if smoke else FitConfig()
    fit = fit_figures(fit_config)
    x_guess = _decode(model, z0.numpy())
    guess_skin = mean_absolute_error_mm(x_guess[:, :v], x[:, :v])
    guess_ridge_skin = mean_absolute_error_mm(_decode(model, z0_ridge.numpy())[:, :v], x[:, :v])
    guess_encoder_skin = mean_absolute_error_mm(_decode(model, z_encoder.numpy())[:, :v], x[:, :v])

    # Barlow Twins cross-correlations on random test quadruplets (as in training, bigger batch).
    code_grid = _encode(model, xs.reshape(n * n, *xs.shape[2:]), ms.reshape(n * n, -1)).reshape(n, n, -1) \
        if smoke else codes.reshape(n, n, -1)
    quad = random_quadruplets(code_grid, BARLOW_QUADRUPLETS, rng)
    # The figures use the C the model was trained with (model.loss); the other one beside them.
    correlation = ckpt["loss_config"].get("barlow_correlation", "standardized")
    other = "raw" if correlation == "standardized" else "standardized"
    ours = barlow_statistics(quad, layout, correlation == "standardized")
    # The same on the training split (59 subjects), from its own seeded draw: what the model
    # reaches where the split does not bound it (barlow.offdiagonal_rms_floor).
    train_grid = train_codes.reshape(*data.pair_table("train")[1].shape[:2], -1)
    on_train = barlow_statistics(random_quadruplets(train_grid, BARLOW_QUADRUPLETS, np.random.default_rng(seed)),
                                 layout, correlation == "standardized")
    latents = layout["skeleton"].stop - layout["skeleton"].start
    barlow = {"barlow_diag_mean": ours["diag_mean"], "barlow_offdiag_rms": ours["offdiag_rms"],
              "barlow_diag_mean_per_matrix": ours["diag_mean_per_matrix"],
              "barlow_correlation": correlation,
              f"barlow_{other}": {k: v for k, v in barlow_statistics(quad, layout, other == "standardized").items()
                                  if k != "diag_mean_per_matrix"},
              "barlow_offdiag_rms_floor": offdiagonal_rms_floor(latents, n),
              "barlow_offdiag_rms_independent": offdiagonal_rms_independent(latents, n, BARLOW_QUADRUPLETS, seed),
              "barlow_offdiag_rms_independent_by_subjects": {
                  str(subjects): offdiagonal_rms_independent(latents, subjects, BARLOW_QUADRUPLETS, seed)
                  for subjects in BARLOW_REFERENCE_SUBJECTS},
              "barlow_train_split": {"diag_mean": on_train["diag_mean"], "offdiag_rms": on_train["offdiag_rms"],
                                     "offdiag_rms_floor": offdiagonal_rms_floor(latents, train_grid.shape[0]),
                                     "offdiag_rms_independent": offdiagonal_rms_independent(
                                         latents, train_grid.shape[0], BARLOW_QUADRUPLETS, seed)},
              "barlow_floor_definition": "the least off-diagonal rms of an exactly invariant part over the "
                                         "split's distinct subjects (evaluation/barlow.py)",
              "barlow_independent_definition": "the mean off-diagonal rms of exactly invariant codes with "
                                               "independent standard-normal latents over that many subjects, "
                                               "through the same quadruplet draw and C (evaluation/barlow.py)"}

    # Decoupling: every soft-tissue entry moved by ±2σ (random signs), skeleton entries kept.
    sigma = train_codes.std(0)
    soft = np.zeros(codes.shape[1], bool)
    soft[layout["soft"]] = soft[layout["circumferences"]] = True
    base = codes[np.arange(DECOUPLING_CODES) % len(codes)]
    signs = rng.choice([-1.0, 1.0], size=base.shape)
    moved = base + np.where(soft, DECOUPLING_SIGMAS * sigma * signs, 0.0)
    motion = np.linalg.norm(_decode(model, moved) - _decode(model, base), axis=-1) * 1e3
    decoupling = {"decoupling_wrap_motion_mm": float(motion[:, v:].mean()),
                  "decoupling_skin_motion_mm": float(motion[:, :v].mean()),
                  "decoupling_wrap_motion_max_mm": float(motion[:, v:].max())}

    # Locality (Fig. 11): arm 38 mm shorter through the measurement input, ours vs PCA.
    regions = region_rows(topology, data.wrap_vertices)
    arm = NAMES.index("arm_length")
    arm_entry = layout["lengths"].start + arm
    entries = measurement_entries(layout)
    directions = model_edit_directions(model, data, train_codes)  # (7, 103) per normalized unit; export computes the same
    shorter = codes.copy()
    shorter[:, arm_entry] += ARM_LENGTH_CHANGE_M / float(model.m_std[arm])
    ours = np.linalg.norm(_decode(model, shorter) - x_hat, axis=-1) * 1e3
    along = codes + directions[arm] * ARM_LENGTH_CHANGE_M / float(model.m_std[arm])
    ours_direction = np.linalg.norm(_decode(model, along) - x_hat, axis=-1) * 1e3
    train_x, train_m = data.pair_table("train")
    pick = rng.choice(train_x.shape[0] * train_x.shape[1], size=min(200 if smoke else 2000, train_x.shape[0] ** 2),
                      replace=False)
    flat_x = train_x.reshape(-1, *train_x.shape[2:])[pick]
    flat_m = train_m.reshape(-1, 7)[pick] * model.m_std.numpy() + model.m_mean.numpy()
    pca = fit_pca_regression(flat_x.reshape(len(pick), -1), flat_m)
    change = np.zeros(7)
    change[arm] = ARM_LENGTH_CHANGE_M
    pca_motion = np.linalg.norm(pca.displacement(change).reshape(-1, 3), axis=-1) * 1e3
    motions = {"ours": ours, "pca": pca_motion, "ours_edit_direction": ours_direction}
    locality = {k: {r: float(motion[..., rows].mean()) for r, rows in regions.items()} for k, motion in motions.items()}
    ratio = {k: locality[k]["leg"] / locality[k]["arm"] for k in locality}
    # The same motions, skin rows and wrap rows apart: whether a region's skin moves with its
    # skeleton or over it (the soft tissue changing with a length input).
    by_layer = {k: {r: {"skin": float(motion[..., rows[rows < v]].mean()), "wrap": float(motion[..., rows[rows >= v]].mean())}
                    for r, rows in regions.items()} for k, motion in motions.items()}

    # Measurement fidelity: each input set to its value ±3 cm, the decoded mesh measured.
    values = m * model.m_std.numpy() + model.m_mean.numpy()  # (S, 7) m, the test samples' own
    fidelity = {}
    for mode in ("input", "edit_direction"):
        per_measurement: dict[str, list[float]] = {name: [] for name in NAMES}
        for i, name in enumerate(NAMES):
            for sign in (-1.0, 1.0):
                step = sign * MEASUREMENT_CHANGE_M / float(model.m_std[i])
                z = codes.copy()
                if mode == "input":
                    z[:, entries[i]] += step
                else:
                    z += directions[i] * step
                decoded = _decode(model, z)
                for s in range(len(z)):
                    got = data.measure(decoded[s].astype(np.float64))[i]
                    per_measurement[name].append(abs(got - (values[s, i] + sign * MEASUREMENT_CHANGE_M)) * 1e3)
        errors = np.concatenate([per_measurement[k] for k in NAMES])
        fidelity[mode] = {"mean": float(errors.mean()), "max": float(errors.max()),
                          **{k: float(np.mean(per_measurement[k])) for k in NAMES}}
    own = np.abs(np.stack([data.measure(s.astype(np.float64)) for s in x_hat]) - values) * 1e3

    history = json.loads(ckpt["history"])
    stages = training_stages(ckpt)
    train_config = ckpt["train_config"]
    report = {
        "sex": sex, "checkpoint": str(checkpoint), "checkpoint_step": int(ckpt["step"]),
        "test_pairs": int(len(x)), "test_subjects": n,
        "error_definition": "*_mae_mm: the paper's Eq. (10), mean |dx|,|dy|,|dz| over rows; "
                            "*_euclidean_mm and every other distance: per-vertex Euclidean",
        "ae_mae_mm": _stats(mean_absolute_error_mm(x_hat, x)),
        "ae_mae_skin_mm": _stats(mean_absolute_error_mm(x_hat[:, :v], x[:, :v])),
        "ae_mae_wrap_mm": _stats(mean_absolute_error_mm(x_hat[:, v:], x[:, v:])),
        "ae_euclidean_mm": _stats(error.mean(1)),
        "ae_euclidean_skin_mm": _stats(error[:, :v].mean(1)), "ae_euclidean_wrap_mm": _stats(error[:, v:].mean(1)),
        "ae_max_vertex_mm": float(per_vertex.max()), "ae_max_error_mm": float(error.max()),
        **fit, "fit_start_skin_mae_mm": _stats(guess_skin),
        "fit_start_encoder_skin_mae_mm": _stats(guess_encoder_skin),
        "fit_start_ridge_skin_mae_mm": _stats(guess_ridge_skin),
        "fit_start_step": dataclasses.asdict(start_config),
        "skin_encoder": encoder_summary,
        "fit_code_units": "Adam on u = (z - mean) / sigma of the training codes (evaluation/fitting.py)",
        **barlow, **decoupling,
        "decoupling_definition": "all 52 soft-group code entries moved by +-2 sigma (random signs) on "
                                 f"{DECOUPLING_CODES} codes of test samples; wrap = wrap rows outside E",
        "locality_mean_displacement_mm": locality,
        "locality_mean_displacement_by_layer_mm": by_layer,
        "locality_leg_to_arm_ratio": ratio,
        "locality_definition": "ours: the arm-length input alone" + (
            " (model_config.local_arm_length: it acts only through its blendshape, weighted by the arm's "
            "skinning weights, so the legs stay by construction)" if model.config.local_arm_length else "")
            + "; ours_edit_direction: the code moved along the arm-length edit direction "
              "(model/edit_directions.py), as the app's slider does",
        "measurement_error_mm": fidelity["input"],
        "measurement_error_edit_direction_mm": fidelity["edit_direction"],
        "measurement_reconstruction_error_mm": {k: float(own[:, i].mean()) for i, k in enumerate(NAMES)},
        "measurement_change_m": MEASUREMENT_CHANGE_M,
        "parameters": int(ckpt["parameters"]),
        "train_wall_minutes": round(sum(stage["wall_minutes"] for stage in stages), 1),
        "train_steps": sum(stage["steps"] for stage in stages),
        "train_samples_seen": sum(stage["steps"] for stage in stages) * 4 * int(train_config["quadruplets"]),
        "train_stages": stages,
        "seed": int(train_config["seed"]), "evaluation_seed": seed,
        "data_config": ckpt["data_config"], "model_config": ckpt["model_config"],
        "loss_config": ckpt["loss_config"], "train_config": train_config,
        "versions": {"python": platform.python_version(), "torch": torch.__version__, "numpy": np.__version__},
        "machine": f"{platform.machine()}, {torch.get_num_threads()} torch threads",
        "validation_history": [{"step": h["step"], "mae_mm": h["validation"]["mae_mm"]} for h in history],
    }
    out.mkdir(parents=True, exist_ok=True)
    figures.error_heatmap(data.template_skin, data.template_wrap, data.wrap_vertices, topology.faces,
                          per_vertex, out / f"model-errors-{sex}{'-smoke' if smoke else ''}.png", sex)
    report["evaluation_wall_seconds"] = round(time.perf_counter() - t0, 1)
    name = f"model-report-{sex}-smoke.json" if smoke else f"model-report-{sex}.json"
    (out / name).write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: report[k] for k in ("ae_mae_mm", "fit_skin_mae_mm", "fit_skeleton_mae_mm",
                                             "barlow_diag_mean", "barlow_offdiag_rms",
                                             "decoupling_wrap_motion_mm", "decoupling_skin_motion_mm",
                                             "locality_leg_to_arm_ratio", "measurement_error_mm",
                                             "measurement_error_edit_direction_mm")}, indent=1),
          file=sys.stderr)
    return report
