"""`python -m training data-report`: builds the layered data of one sex and measures it.

Every figure of the training-data report is computed here from the data itself; nothing is
tuned toward a threshold. Writes DIR/data-report-<sex>.json, PNG figures and the measurement definitions with their test
vectors (DIR/measurements-<sex>.json, DIR/measurement-test-vectors-<sex>.json), which export
puts in the bundle.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
import platform
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from training.anatomy.wrap import WrapConfig
from training.data import body_model, figures, population as population_module
from training.data.config import PopulationConfig, TransferConfig
from training.data.layered_data import LayeredData, build_layered_data, layered_skins, skeleton_layer
from training.data.sampler import split_subjects
from training.data.transfer import SurfaceTransfer, TransferSystem, offset_transfer
from training.geometry import checks, tets as tet_mesh

METHODS = ("volumetric", "surface", "offset")


def measurement_outputs(out: pathlib.Path, sex: str) -> dict[str, pathlib.Path]:
    """The data report's measurement files in `out`, by the bundle file each becomes (export
    copies them into the bundle as they are)."""
    return {"measurements.json": out / f"measurements-{sex}.json",
            "measurement-test-vectors.json": out / f"measurement-test-vectors-{sex}.json"}


@dataclasses.dataclass(frozen=True)
class DataReportConfig:
    """The ``data-report`` command: the population to build and where the report goes."""

    population: PopulationConfig = PopulationConfig()
    out: pathlib.Path = pathlib.Path("training/reports")


def run_data_report(command: DataReportConfig, log=print) -> dict:
    config, out = command.population, command.out
    started = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    log(f"data-report: {config.sex}, {config.subjects} subjects, seed {config.seed}")
    data = build_layered_data(config, WrapConfig())
    topology = data.topology
    faces, e_mask = topology.faces, topology.e_vertex_mask
    log(f"  layered data built ({time.perf_counter() - started:.1f} s)")

    system = TransferSystem(data.skins.mean(0), data.wraps.mean(0), faces, e_mask, TransferConfig(),
                            split_wrap=data.carried_wraps.mean(0))
    points = system.points(data.skins, data.wraps)  # (N, P, 3): the layers' and the checks' tet meshes
    layers = system.layers(data.skins, data.wraps, points)
    surface = SurfaceTransfer(data.skins.mean(0), faces, e_mask)

    report: dict = {
        "sex": config.sex, "seed": config.seed, "subjects": config.subjects,
        "skin_vertices": int(topology.vertex_count), "skin_faces": int(len(faces)),
        "e_vertices": int(e_mask.sum()),
        "wrap_vertices_without_E": int((~e_mask).sum()),
        "tets": int(len(system.tets)),
        "bone_vertices": int(len(data.template.skeleton.vertices)),
        "bone_faces": int(len(data.template.skeleton.faces)),
        "bone_parts": len(data.template.skeleton.part_names),
        "config": {"population": dataclasses.asdict(config), "wrap": dataclasses.asdict(WrapConfig()),
                   "transfer": dataclasses.asdict(TransferConfig())},
    }
    report.update(_layer_checks(data, system, points))
    log(f"  layer checks done ({time.perf_counter() - started:.1f} s)")
    report["skeleton_separation_max_mm"] = _skeleton_separation(data)
    report["identity_transfer_max_mm"] = float(max(
        np.abs(system.transfer(layers, i, i) - data.skins[i]).max() for i in range(len(data.skins))) * 1e3)
    pair_figures, vertex_errors = _pair_figures(data, system, layers, surface, log, started)
    report.update(pair_figures)
    report.update(_population_figures(data, config))
    report["joint_motion_with_tissue_mm"] = _joint_motion(data)
    report["measurements_cm"] = _measurements(data, out, log)
    splits = split_subjects(config.subjects, config.seed)
    report["splits"] = {name: {"subjects": len(ids), "cartesian_pairs": len(ids) ** 2}
                        for name, ids in splits.items()}

    figures.template_views(data, out / f"template-{config.sex}.png")
    figures.tissues_on_one_skeleton(data, system, layers, out / f"fig5-row-{config.sex}.png")
    figures.population_histograms(data, out / f"population-{config.sex}.png")
    figures.method_error_maps(data, vertex_errors, out / f"transfer-errors-{config.sex}.png")
    figures.joint_motion(data, out / f"joint-motion-{config.sex}.png")
    report["figures"] = sorted(p.name for p in out.glob(f"*-{config.sex}.png"))
    report["versions"] = _versions()
    report["wall_seconds"] = round(time.perf_counter() - started, 1)
    path = out / f"data-report-{config.sex}.json"
    path.write_text(json.dumps(report, indent=2) + "\n")
    log(f"  wrote {path} ({report['wall_seconds']} s)")
    return report


def _layer_checks(data: LayeredData, system: TransferSystem, subject_points: np.ndarray) -> dict:
    """Tissue thickness, tet inversion and wrap self-intersection over every subject, whose tet
    meshes (N, P, 3) are `subject_points`."""
    e_mask = data.topology.e_vertex_mask
    faces = data.topology.faces
    thickness, inverted, intersections, bones_out = [], [], 0, 0
    straight_inverted, moved_vertices, largest_move = [], [], 0.0
    turned_over = inverted_in_turned = unsplittable = 0
    mean_points = system.points(data.skins.mean(0), data.wraps.mean(0))
    mean_inverted = checks.inverted_tets(mean_points, system.tets)
    for i in range(len(data.skins)):
        distance = checks.signed_distance(data.wraps[i][~e_mask], data.skins[i], faces)
        thickness.append(-distance.max())
        points = subject_points[i]
        volumes = tet_mesh.tet_signed_volumes(points, system.tets)
        inverted.append(int((volumes <= 0).sum()))
        # The same tets on the straight fibers, before the interior levels are untangled.
        straight = tet_mesh.stack_layers(data.skins[i], data.wraps[i], system.tissue_layers)
        straight_volumes = tet_mesh.tet_signed_volumes(straight, system.tets)
        straight_inverted.append(int((straight_volumes <= 0).sum()))
        move = np.linalg.norm(points - straight, axis=1)
        moved_vertices.append(int((move > 0).sum()))
        largest_move = max(largest_move, float(move.max()))
        turned = _turned_over_faces(data.skins[i], data.wraps[i], faces, system.prism_faces)
        turned_over += len(turned)
        inverted_in_turned += int(np.isin(system.tet_face[straight_volumes <= 0], turned).sum())
        unsplittable += int((tet_mesh.best_split_smallest_volumes(
            faces[turned], data.topology.vertex_count, straight, system.tissue_layers) <= 0).sum())
        pairs = checks.self_intersecting_face_pairs(data.wraps[i], faces)
        outside = ~e_mask[faces[pairs]].all(-1).all(-1) if len(pairs) else np.zeros(0, bool)
        intersections += int(outside.sum())
    for i in range(min(len(data.skins), 5)):
        bones = data.subject_bones(i)
        bones_out += int((checks.signed_distance(bones, data.wraps[i], faces) > 0).sum())
    return {
        "min_tissue_thickness_mm": float(np.min(thickness) * 1e3),
        "inverted_tets": int(sum(inverted)), "inverted_tets_mean_mesh": int(mean_inverted),
        "inverted_tets_per_subject_max": int(max(inverted)),
        "inverted_tets_fraction": float(sum(inverted) / (len(inverted) * len(system.tets))),
        # What untangle_interior had to do: the tets straight fibers would invert, and how
        # many interior vertices it moved (largest count of one subject) and how far.
        "inverted_tets_straight_fibers": int(sum(straight_inverted)),
        "interior_vertices_moved_per_subject_max": int(max(moved_vertices)),
        "interior_vertices_moved_fraction": float(np.mean(moved_vertices) / max(
            1, system.tissue_layers - 1) / data.topology.vertex_count),
        "interior_max_move_mm": largest_move * 1e3,
        "prisms_turned_over": turned_over,
        "inverted_tets_in_turned_over_prisms": inverted_in_turned,
        "turned_over_prisms_no_split_keeps_positive": unsplittable,
        "wrap_self_intersections": intersections,
        "bone_vertices_outside_wrap_first5": bones_out,
    }


def _turned_over_faces(skin: np.ndarray, wrap: np.ndarray, faces: np.ndarray,
                       prism_faces: np.ndarray) -> np.ndarray:
    """Prism faces whose skin triangle faces away from its wrap triangle (normals more than
    90° apart): there the skin has slid over the wrap by about the prism's own width or more,
    which is where inverted tets come from; the report also counts those that no split of
    their own can keep positive (tets.best_split_smallest_volumes)."""
    normal = lambda x: np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
    f = faces[prism_faces]
    return prism_faces[(normal(skin[f]) * normal(wrap[f])).sum(1) <= 0]


def _skeleton_separation(data: LayeredData) -> float:
    """Largest wrap difference between bodies sharing skeletal but not soft-tissue parameters,
    each computed from its own full parameter vector."""
    population = data.population
    k = np.zeros(len(population), dtype=int)
    bodies = population.combine(k, np.arange(len(population)))
    wraps = skeleton_layer(data.template, *bodies).wraps
    return float(np.abs(wraps - wraps[0]).max() * 1e3)


def _pair_figures(data: LayeredData, system: TransferSystem, layers, surface: SurfaceTransfer,
                  log, started: float) -> tuple[dict, dict[str, np.ndarray]]:
    """All N² pairs: transfer timing, error against anny's ground truth, protrusions; and the
    mean per-vertex error (V,) of each method, in meters, for the error maps."""
    population = data.population
    n = len(population)
    e_mask, faces = data.topology.e_vertex_mask, data.topology.faces
    skeleton_index, tissue_index = np.divmod(np.arange(n * n), n)
    anny_truth = body_model.rest_skins(*population.combine(skeleton_index, tissue_index)) \
        + data.layer.ground_offsets[skeleton_index][:, None, :]  # stood on the ground as skeleton j
    # Made as a subject's skin is: over skeleton j's wrap, with tissue i's scale.
    truth = layered_skins(anny_truth, data.wraps[skeleton_index], population.tissue_scales[tissue_index],
                          data.wrap_config)
    del anny_truth
    errors = {m: [] for m in METHODS}
    errors_outside = {m: [] for m in METHODS}
    protruding = {m: 0 for m in METHODS}
    vertex_errors = {m: np.zeros(data.topology.vertex_count) for m in METHODS}
    seconds = 0.0
    # The protrusion checks (a BVH query of every wrap vertex, most of the loop's time) run on
    # both cores: warp's CPU kernels release the GIL. Each pair's checks finish before the next
    # pair's transfer is timed, so the timing sees an idle machine.
    with ThreadPoolExecutor(max_workers=2) as pool:
        for pair, (j, i) in enumerate(zip(skeleton_index, tissue_index)):
            tick = time.perf_counter()
            results = {"volumetric": system.transfer(layers, j, i)}
            seconds += time.perf_counter() - tick
            results["surface"] = surface.transfer(data.skins[i], data.wraps[i], data.skins[j], data.wraps[j])
            results["offset"] = offset_transfer(data.skins[i], data.wraps[i], data.wraps[j])
            pierced = {method: pool.submit(checks.signed_distance, data.wraps[j][~e_mask], skin, faces)
                       for method, skin in results.items()}
            for method, skin in results.items():
                distance = np.linalg.norm(skin - truth[pair], axis=1)
                vertex_errors[method] += distance / (n * n)
                errors[method].append(distance.mean())
                errors_outside[method].append(distance[~e_mask].mean())
            for method, signed in pierced.items():
                if signed.result().max() > 0:
                    protruding[method] += 1
            if pair % 200 == 0:
                log(f"  pairs {pair}/{n * n} ({time.perf_counter() - started:.1f} s)")
    summary = lambda values: {m: round(float(np.mean(v)) * 1e3, 3) for m, v in values.items()}
    return {
        "pairs": n * n,
        "transfer_ms_per_pair": round(seconds / (n * n) * 1e3, 3),
        "gt_transfer_mae_mm": summary(errors),
        "gt_transfer_mae_outside_e_mm": summary(errors_outside),
        "protruding_samples": protruding,
    }, vertex_errors


def _population_figures(data: LayeredData, config: PopulationConfig) -> dict:
    skins = data.skins
    stature = skins[..., 2].max(1) - skins[..., 2].min(1)
    bmi = population_module.body_mass_index(skins)
    describe = lambda x: {"min": round(float(x.min()), 3), "q1": round(float(np.percentile(x, 25)), 3),
                          "median": round(float(np.median(x)), 3), "q3": round(float(np.percentile(x, 75)), 3),
                          "max": round(float(x.max()), 3)}
    from training.data import coverage

    measures = coverage.subject_measures(skins, population_module.subject_ages(config))
    return {"height_m": describe(stature), "bmi": describe(bmi), "bmi_density_kg_m3": 980.0,
            "population_coverage": coverage.coverage(measures)}


def _joint_motion(data: LayeredData) -> dict:
    """How far anny's own joints move when only the soft tissue changes (ground truth's
    plausibility): max over subjects of the rig joint displacement against the reference."""
    population = data.population
    actual = body_model.rest_bodies(*population.subjects()).bone_heads
    reference = body_model.rest_bodies(*population.reference_tissue()).bone_heads
    motion = np.linalg.norm(actual - reference, axis=-1)  # (N, bones)
    labels = data.topology.bone_labels
    worst = np.argsort(motion.max(0))[::-1][:8]
    return {labels[b]: round(float(motion[:, b].max() * 1e3), 1) for b in worst}


def _measurements(data: LayeredData, out: pathlib.Path, log) -> dict:
    """Defines the seven measurements on the template, writes definitions and test vectors
    (``measurement_outputs``), and summarizes them over the subjects (cm)."""
    from training.data.measurements import define_measurements, measure, measurement_files

    t = data.template
    definitions = define_measurements(t.skin, t.wrap, t.bone_heads, data.topology)
    values = [measure(skin, wrap, definitions) for skin, wrap in zip(data.skins, data.wraps)]
    heaviest = int(np.argmax(population_module.body_mass_index(data.skins)))
    cases = {"template": (t.skin, t.wrap), "subject-0": (data.skins[0], data.wraps[0]),
             f"subject-{heaviest}": (data.skins[heaviest], data.wraps[heaviest])}
    definition_file, vectors = measurement_files(definitions, cases)
    paths = measurement_outputs(out, data.population.sex)
    for name, payload in (("measurements.json", definition_file), ("measurement-test-vectors.json", vectors)):
        paths[name].write_text(json.dumps(payload, separators=(",", ":")) + "\n")
    log(f"  wrote measurement definitions and test vectors to {out}")
    return {name: {"min": round(min(v[name] for v in values) * 100, 1),
                   "max": round(max(v[name] for v in values) * 100, 1)} for name in values[0]}


def _versions() -> dict:
    import importlib.metadata as metadata

    names = ("anny", "torch", "numpy", "scipy", "warp-lang", "trimesh")
    return {"python": platform.python_version(), **{n: metadata.version(n) for n in names}}
