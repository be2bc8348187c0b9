"""`python -m training fit-benchmark`: the browser's scan fit on bodies unlike the training
population, scanned as a clinic delivers them (shifted_population.py, clinic_scan.py,
bundle_fit.py).

Each body is anny's, with its own skeleton layer from the data pipeline (the training
template carried to its skeleton and pushed under its innermost skin, as for a training
subject). Two errors per fit, both Eq. (10)'s mean absolute error over vertices and x, y, z:
- fit_skin_mae_mm, the panel's "Skin error": the fitted skin g(z̃) against the scan as fitted
  (noise included, as a clinician sees it), and beside it the same against the noise-free skin;
- fit_skeleton_mae_mm: the skeleton wrap the fit infers from the skin against the body's own
  wrap outside region E, the body moved rigidly onto the fitted scan first (Kabsch of its
  noise-free skin onto the scan as fitted, vertex to vertex), so that only shape is measured.
The folder DIR/fit-benchmark-<sex>-sample/ holds a fixed sample of the scans with their truth,
which the page fits through its own flow (scripts/bench-fit.mjs) to check that the two agree.
"""
from __future__ import annotations

import base64
import dataclasses
import hashlib
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from training.benchmark.bundle_fit import BundleModel, FitSettings, fit_scan, import_scan, kabsch
from training.benchmark.clinic_scan import ClinicScanConfig, clinic_scan, obj_text
from training.benchmark.shifted_population import ShiftedPopulationConfig, draw_shifted_bodies, mesh_bmi, stature

FORMAT = "tailorme-fit-benchmark/1"
SAMPLE_FORMAT = "tailorme-fit-benchmark-sample/1"
# The figures a fit must reach on these bodies, each sex (mm).
TARGETS = {"fit_skin_mae_mm.median": 3.0, "fit_skin_mae_mm.p90": 5.0, "strata.*.fit_skin_mae_mm.median": 4.0,
           "fit_skeleton_mae_mm.median": 6.0, "fit_skeleton_mae_mm.p90": 9.0}


@dataclasses.dataclass(frozen=True)
class FitBenchmarkConfig:
    sex: str = "female"
    out: Path = Path("training/reports")
    # The bundle whose graphs are fitted; default public/models/<sex>.
    bundle: Path | None = None
    bodies: int = 100
    seed: int = 20261224
    # Scans written for the page to fit (every k-th body, k = bodies // page_sample).
    page_sample: int = 10
    scan: ClinicScanConfig = ClinicScanConfig()
    fit: FitSettings = FitSettings()

    def population(self, density: float) -> ShiftedPopulationConfig:
        return ShiftedPopulationConfig(sex=self.sex, bodies=self.bodies, seed=self.seed, density_kg_per_m3=density)

    def bundle_dir(self) -> Path:
        return self.bundle if self.bundle is not None else Path("public/models") / self.sex


def spread(values) -> dict[str, float]:
    v = np.asarray(values, dtype=float)
    return {"median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "max": float(v.max()),
            "min": float(v.min()), "mean": float(v.mean())}


def bmi_stratum(bmi: float) -> str:
    return "bmi<17.5" if bmi < 17.5 else "bmi17.5-30" if bmi < 30 else "bmi30-40" if bmi < 40 else "bmi>40"


def age_stratum(age: float) -> str:
    return "age<18" if age < 18 else "age18-60" if age <= 60 else "age>60"


def stature_stratum(height_m: float) -> str:
    low = np.floor(height_m * 10) / 10
    return f"stature{low:.1f}-{low + 0.1:.1f}m"


def skeleton_truth(sex: str, phenotypes: np.ndarray, local_changes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Skins (B, V, 3) and skeleton wraps (B, V, 3) of bodies, as the data pipeline makes a
    training subject's: the training template's skeleton carried to each body's skeleton, the
    bodies stood on the ground."""
    from training.data import body_model
    from training.data.config import PopulationConfig
    from training.data.layered_data import build_template, layered_skins, skeleton_layer

    template = build_template(PopulationConfig(sex=sex))
    wraps, skins = [], []
    for start in range(0, len(phenotypes), 16):
        p, c = phenotypes[start:start + 16], local_changes[start:start + 16]
        layer = skeleton_layer(template, p, c)
        wraps.append(layer.wraps)
        anny_skins = body_model.rest_skins(p, c) + layer.ground_offsets[:, None, :]
        skins.append(layered_skins(anny_skins, layer.wraps, np.ones(len(p))))
    return np.concatenate(skins), np.concatenate(wraps)


def _b64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype="<f4").tobytes()).decode()


def _versions() -> dict:
    import anny
    import onnxruntime
    import torch

    from training.data import numerics

    return {"python": platform.python_version(), "numpy": np.__version__, "onnxruntime": onnxruntime.__version__,
            "torch": torch.__version__, "anny": getattr(anny, "__version__", "unknown"),
            "numerics": numerics.environment()}


def run_fit_benchmark(config: FitBenchmarkConfig) -> dict:
    started = time.time()
    bundle = config.bundle_dir()
    model = BundleModel(bundle)
    if model.info["sex"] != config.sex:
        raise ValueError(f"{bundle} holds the {model.info['sex']} model, not {config.sex}")
    density = float(model.info.get("density_kg_per_m3", 1010.0))
    print(f"fit-benchmark {config.sex}: drawing {config.bodies} bodies (seed {config.seed})", file=sys.stderr)
    bodies = draw_shifted_bodies(config.population(density))
    print(f"fit-benchmark {config.sex}: skeleton layers ({time.time() - started:.0f} s)", file=sys.stderr)
    skins, wraps = skeleton_truth(config.sex, bodies.phenotypes, bodies.local_changes)
    e_mask = np.frombuffer(base64.b64decode(_topology(bundle)["e_mask_u8_base64"]), np.uint8).astype(bool)
    outside_e = np.flatnonzero(~e_mask)
    n = model.vertex_count
    bmi, heights = mesh_bmi(skins, density), stature(skins)
    rng = np.random.default_rng(config.seed + 1)
    every = max(1, config.bodies // max(1, config.page_sample)) if config.page_sample else 0
    sample_dir = Path(config.out) / f"fit-benchmark-{config.sex}-sample"
    sample: list[dict] = []
    rows = []
    for i in range(config.bodies):
        scan = clinic_scan(skins[i], rng, config.scan)
        # The scan as its file holds it (0.01 mm steps), which is what the page reads.
        text = obj_text(scan.points, scan.unit)
        points = np.array(text.split(), dtype=object).reshape(-1, 4)[:, 1:].astype(np.float32)
        fit_started = time.perf_counter()
        imported = import_scan(points, model)
        fit = fit_scan(model, imported.skin, config.fit)
        seconds = time.perf_counter() - fit_started
        onto = kabsch(skins[i], fit.scan_skin)
        truth_skin, truth_wrap = onto.apply(skins[i]), onto.apply(wraps[i])
        row = {
            "id": f"b{i:03d}", "age_years": float(bodies.age_years[i]), "bmi": float(bmi[i]),
            "stature_m": float(heights[i]), "target_bmi": float(bodies.target_bmi[i]),
            "target_stature_m": float(bodies.target_stature_m[i]), "one_sided": bool(bodies.one_sided[i]),
            "strata": {"bmi": bmi_stratum(bmi[i]), "age": age_stratum(bodies.age_years[i]),
                       "stature": stature_stratum(heights[i])},
            "unit": scan.unit, "unit_found": imported.unit, "mirrored_found": imported.mirrored,
            "noise_mm": scan.noise_mm, "turn_degrees": scan.turn_degrees,
            "encoder_mae_mm": fit.encoder_mae_mm, "start_mae_mm": fit.start_mae_mm,
            "fit_skin_mae_mm": fit.mae_mm,
            "fit_skin_to_truth_mae_mm": float(np.abs(fit.decoded[:n] - truth_skin).mean() * 1e3),
            "fit_skeleton_mae_mm": float(np.abs(fit.decoded[n:][outside_e] - truth_wrap[outside_e]).mean() * 1e3),
            "steps": fit.steps, "step_halvings": fit.step_halvings, "stop_reason": fit.stop_reason,
            "placement_rounds": fit.placement_rounds, "fit_seconds": seconds,
        }
        rows.append(row)
        print(f"  {row['id']} age {row['age_years']:4.1f} BMI {row['bmi']:4.1f} {row['stature_m']:.2f} m: "
              f"skin {row['fit_skin_mae_mm']:.2f} mm (start {row['start_mae_mm']:.2f}), skeleton "
              f"{row['fit_skeleton_mae_mm']:.2f} mm, {fit.steps} steps, {fit.stop_reason}", file=sys.stderr)
        if every and i % every == 0 and len(sample) < config.page_sample:
            sample_dir.mkdir(parents=True, exist_ok=True)
            (sample_dir / f"{row['id']}.obj").write_text(text)
            sample.append({"id": row["id"], "file": f"{row['id']}.obj", "truth_skin_f32": _b64(skins[i]),
                           "truth_wrap_f32": _b64(wraps[i]), "strata": row["strata"],
                           "python": {k: row[k] for k in ("fit_skin_mae_mm", "fit_skeleton_mae_mm", "steps",
                                                          "step_halvings", "stop_reason", "start_mae_mm")}})
    report = _report(config, bundle, bodies, rows, started)
    out = Path(config.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"fit-benchmark-{config.sex}.json").write_text(json.dumps(report, indent=1) + "\n")
    if sample:
        (sample_dir / "manifest.json").write_text(json.dumps({
            "format": SAMPLE_FORMAT, "sex": config.sex, "seed": config.seed,
            "wrap_vertices_outside_e": outside_e.tolist(), "bodies": sample}) + "\n")
    print(json.dumps({k: report[k] for k in ("fit_skin_mae_mm", "fit_skeleton_mae_mm", "targets_met")}, indent=1))
    return report


def _topology(bundle: Path) -> dict:
    return json.loads((bundle / "topology.json").read_text())


def _report(config: FitBenchmarkConfig, bundle: Path, bodies, rows: list[dict], started: float) -> dict:
    figures = {key: spread([r[key] for r in rows]) for key in (
        "fit_skin_mae_mm", "fit_skeleton_mae_mm", "fit_skin_to_truth_mae_mm", "encoder_mae_mm", "start_mae_mm",
        "steps", "step_halvings", "fit_seconds")}
    strata: dict[str, dict] = {}
    for kind in ("bmi", "age", "stature"):
        for name in sorted({r["strata"][kind] for r in rows}):
            members = [r for r in rows if r["strata"][kind] == name]
            strata[name] = {"bodies": len(members), **{key: spread([r[key] for r in members]) for key in (
                "fit_skin_mae_mm", "fit_skeleton_mae_mm", "start_mae_mm")}}
    bmi = np.array([r["bmi"] for r in rows])
    met = {
        "fit_skin_mae_mm.median": figures["fit_skin_mae_mm"]["median"] <= TARGETS["fit_skin_mae_mm.median"],
        "fit_skin_mae_mm.p90": figures["fit_skin_mae_mm"]["p90"] <= TARGETS["fit_skin_mae_mm.p90"],
        "strata.*.fit_skin_mae_mm.median": all(s["fit_skin_mae_mm"]["median"] <= TARGETS["strata.*.fit_skin_mae_mm.median"]
                                               for s in strata.values()),
        "fit_skeleton_mae_mm.median": figures["fit_skeleton_mae_mm"]["median"] <= TARGETS["fit_skeleton_mae_mm.median"],
        "fit_skeleton_mae_mm.p90": figures["fit_skeleton_mae_mm"]["p90"] <= TARGETS["fit_skeleton_mae_mm.p90"],
    }
    model_json = (bundle / "model.json").read_bytes()
    return {
        "format": FORMAT, "sex": config.sex, "seed": config.seed, "bodies": len(rows),
        "command": f"python -m training fit-benchmark --sex {config.sex} --out {config.out}",
        "bundle": {"path": str(bundle), "model_json_sha256": hashlib.sha256(model_json).hexdigest()},
        "definitions": {
            "fit_skin_mae_mm": "Eq. (10) mean absolute error of the fitted skin against the scan as fitted "
                               "(the panel's Skin error; scan noise included)",
            "fit_skin_to_truth_mae_mm": "the same against the body's noise-free skin, moved onto the scan",
            "fit_skeleton_mae_mm": "Eq. (10) of the inferred skeleton wrap against the body's own wrap from the "
                                   "data pipeline, outside region E, the body moved onto the scan as fitted (Kabsch)",
            "strata": "BMI on the mesh at the bundle's density; anny morphological age; stature on the skin",
        },
        "fit_settings": dataclasses.asdict(config.fit), "scan_corruption": dataclasses.asdict(config.scan),
        "population": {
            "definition": dataclasses.asdict(config.population(float(json.loads(model_json).get("density_kg_per_m3", 1010)))),
            "bmi": {"min": float(bmi.min()), "max": float(bmi.max()), "below_17_5": int((bmi < 17.5).sum()),
                    "above_40": int((bmi > 40).sum())},
            "age_years": spread([r["age_years"] for r in rows]),
            "stature_m": spread([r["stature_m"] for r in rows]),
            "one_sided": int(sum(r["one_sided"] for r in rows)),
            "bmi_target_reached_within_1": int(sum(abs(r["bmi"] - r["target_bmi"]) <= 1 for r in rows)),
        },
        **figures,
        "stop_reasons": {reason: sum(r["stop_reason"] == reason for r in rows) for reason in sorted({r["stop_reason"] for r in rows})},
        "placement": {"unit_found_ok": sum(r["unit"] == r["unit_found"] for r in rows),
                      "mirrored_found": sum(r["mirrored_found"] for r in rows)},
        "strata": strata, "targets": TARGETS, "targets_met": met,
        "versions": _versions(), "wall_seconds": time.time() - started, "per_body": rows,
    }
