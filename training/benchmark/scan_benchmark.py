"""`python -m training scan-benchmark`: raw-like scans of held-out bodies for the browser's
registration of raw scans, with the truth each should register to.

Bodies: the fit benchmark's shifted population (shifted_population.py: ages 14-80, BMI 13-50,
stature ends, one-sided fat), drawn with a seed of its own, each with its skin in the template's
topology and rest pose and its own skeleton layer's wrap (fit_benchmark.skeleton_truth), the
truth files. Each body is posed a little away from rest (scan_pose.py), contoured into its own
triangulation at each density (raw_scan.py: about 20k, 200k and 1M vertices), corrupted as a
scanner would (holes, noise, strays, a floor), turned into the file's frame and written in one
of the raw formats (scan_files.py). Five refusal files per sex stand beside them (a sphere, a
chair, a torso alone, the legs alone, a third of a body), which registration must refuse.

The file's frame: a posed body point x in the model's frame (meters, z up, feet at z = 0, -y the
body's front, +x its left) is in the file at

    file = scale * R @ (F @ x) + t

with F = diag(-1, 1, 1) when `mirrored` (else the identity), R = turn(up, facing) @ axes(up):
axes("z") the identity, axes("y") the rows (1, 0, 0), (0, 0, 1), (0, -1, 0) (model z to file y,
the front to file +z), and turn a rotation by facing_deg about the file's up axis (right-handed);
scale 1, 100 or 1000 for m, cm or mm; t the offset in the file's units. The manifest's `to_file`
holds R (row-major), scale, mirrored and t; the body's x comes from its rest skin (the truth
file) by the recorded pose: `scan_pose.apply_pose(rig, truth, rotations, translation)`. In a
GLB with a node translation the positions hold file - t and the node's translation holds t.

Outputs: DIR/scan-benchmark-<sex>.json (the record: config, seeds, versions, wall time, every
scan's metadata) and DIR/scan-benchmark-<sex>-sample/ (the files, the truth files as
little-endian float32, V x 3 in rest pose, meters, the model's frame, and manifest.json).
"""
from __future__ import annotations

import dataclasses
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from training.benchmark import raw_scan, scan_files
from training.benchmark.fit_benchmark import skeleton_truth
from training.benchmark.raw_scan import CorruptionConfig, SurfaceQueries
from training.benchmark.scan_pose import BundleRig, ScanPoseConfig, pose_body, read_bundle_rig
from training.benchmark.shifted_population import ShiftedPopulationConfig, draw_shifted_bodies, mesh_bmi, stature

FORMAT = "tailorme-scan-benchmark/1"
SAMPLE_FORMAT = "tailorme-scan-benchmark-sample/1"
UNITS = {"m": 1.0, "cm": 100.0, "mm": 1000.0}
# Formats per density: ASCII and STL are kept to the densities whose files stay small.
MESH_FORMATS = {"small": ("obj", "ply-binary", "ply-ascii", "stl-binary", "glb"), "large": ("ply-binary", "glb")}
CLOUD_FORMATS = {"small": ("obj", "ply-binary", "ply-ascii", "glb"), "large": ("ply-binary", "glb")}
LARGE_VERTICES = 500_000
SEX_STREAMS = {"female": 0, "male": 1}


@dataclasses.dataclass(frozen=True)
class ScanBenchmarkConfig:
    sex: str = "female"
    out: Path = Path("training/reports")
    # The bundle whose rig poses the bodies (and whose density gives BMI); default public/models/<sex>.
    bundle: Path | None = None
    bodies: int = 40
    # Its own seed: not the training population's (0), not the fit benchmark's (20261224).
    seed: int = 20261225
    # (name, vertices asked) of each density.
    densities: tuple[tuple[str, int], ...] = (("20k", 20_000), ("200k", 200_000), ("1M", 1_000_000))
    # Bodies whose scans the page registers (every k-th body, k = bodies // bench_bodies).
    bench_bodies: int = 10
    bench_only: bool = False
    point_cloud_share: float = 0.25
    mirrored_share: float = 0.1
    # Of GLB files, this share keeps the offset in the node's translation.
    glb_node_offset_share: float = 0.5
    # The refusal files are cut from the first body's scan at this density (index into densities).
    refusal_density: int = 1
    pose: ScanPoseConfig = ScanPoseConfig()
    corruption: CorruptionConfig = CorruptionConfig()

    def bundle_dir(self) -> Path:
        return self.bundle if self.bundle is not None else Path("public/models") / self.sex

    def population(self, density: float) -> ShiftedPopulationConfig:
        return ShiftedPopulationConfig(sex=self.sex, bodies=self.bodies, seed=self.seed, density_kg_per_m3=density)

    def bench_indices(self) -> list[int]:
        every = max(1, self.bodies // max(1, self.bench_bodies))
        return list(range(0, self.bodies, every))[:self.bench_bodies]


def densities_option(text: str) -> tuple[tuple[str, int], ...]:
    """'20000,200000,1000000' -> (('20k', 20000), ('200k', 200000), ('1M', 1000000))."""
    out = []
    for part in text.split(","):
        count = int(float(part))
        if count < 100:
            raise ValueError(f"a density of {count} vertices is too few for a body")
        name = f"{count // 1_000_000}M" if count % 1_000_000 == 0 else f"{count // 1000}k" if count % 1000 == 0 else str(count)
        out.append((name, count))
    return tuple(out)


def axes_matrix(up: str) -> np.ndarray:
    if up == "z":
        return np.eye(3)
    if up == "y":
        return np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    raise ValueError(f"up must be 'y' or 'z', not {up!r}")


def turn_matrix(up: str, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    if up == "z":
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclasses.dataclass(frozen=True)
class FileFrame:
    units: str
    up: str
    facing_deg: float
    mirrored: bool
    translation: np.ndarray  # file units

    @property
    def scale(self) -> float:
        return UNITS[self.units]

    @property
    def rotation(self) -> np.ndarray:
        return turn_matrix(self.up, self.facing_deg) @ axes_matrix(self.up)

    def to_file(self, points: np.ndarray) -> np.ndarray:
        x = points * np.array([-1.0, 1.0, 1.0]) if self.mirrored else points
        return self.scale * x @ self.rotation.T + self.translation

    def from_file(self, points: np.ndarray) -> np.ndarray:
        x = ((points - self.translation) / self.scale) @ self.rotation
        return x * np.array([-1.0, 1.0, 1.0]) if self.mirrored else x

    def record(self) -> dict:
        return {"rotation": [float(v) for v in self.rotation.ravel()], "scale": self.scale,
                "mirrored": self.mirrored, "translation": [float(v) for v in self.translation]}


def file_frame_of(record: dict) -> tuple[np.ndarray, float, bool, np.ndarray]:
    """R (3, 3), scale, mirrored and t of a manifest's `to_file`."""
    return (np.array(record["rotation"], dtype=np.float64).reshape(3, 3), float(record["scale"]),
            bool(record["mirrored"]), np.array(record["translation"], dtype=np.float64))


def draw_frame(rng: np.random.Generator, mirrored: bool) -> FileFrame:
    units = ("m", "cm", "mm")[int(rng.integers(3))]
    up = "y" if rng.random() < 0.5 else "z"
    facing = float(np.round(rng.uniform(0.0, 360.0), 1))
    offset_m = np.array([rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 1.0)])
    # The offset's vertical part goes along the file's up axis.
    offset_m = axes_matrix(up) @ offset_m
    return FileFrame(units, up, facing, mirrored, offset_m * UNITS[units])


def _versions() -> dict:
    import scipy
    import trimesh
    import warp

    try:
        from importlib.metadata import version

        anny = version("anny")
    except Exception:  # noqa: BLE001 - a version string is all that is wanted
        anny = "unknown"
    return {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "warp": warp.__version__, "trimesh": trimesh.__version__, "anny": anny}


def _assignments(rng: np.random.Generator, count: int, share: float) -> np.ndarray:
    """Exactly ceil(share * count) of count marked, at random places."""
    marked = np.zeros(count, dtype=bool)
    marked[rng.permutation(count)[:math.ceil(share * count)]] = True
    return marked


def _write(path: Path, file_format: str, points: np.ndarray, triangles: np.ndarray | None,
           frame: FileFrame, node_offset: bool) -> None:
    if node_offset:
        scan_files.write_scan(path, file_format, points - frame.translation, triangles, frame.translation)
    else:
        scan_files.write_scan(path, file_format, points, triangles)


def run_scan_benchmark(config: ScanBenchmarkConfig) -> dict:
    started = time.time()
    timings: dict[str, float] = {}
    bundle = config.bundle_dir()
    model_info = json.loads((bundle / "model.json").read_text())
    if model_info.get("sex", config.sex) != config.sex:
        raise ValueError(f"{bundle} holds the {model_info['sex']} model, not {config.sex}")
    density = float(model_info.get("density_kg_per_m3", 1010.0))
    rig = read_bundle_rig(bundle / "rig.json")
    import trimesh

    from training.data import body_model

    faces = body_model.topology().faces
    print(f"scan-benchmark {config.sex}: drawing {config.bodies} bodies (seed {config.seed})", file=sys.stderr)
    bodies = draw_shifted_bodies(config.population(density))
    timings["bodies_s"] = time.time() - started
    skins, wraps = skeleton_truth(config.sex, bodies.phenotypes, bodies.local_changes)
    timings["skeleton_layers_s"] = time.time() - started - timings["bodies_s"]
    print(f"scan-benchmark {config.sex}: skeleton layers ({time.time() - started:.0f} s)", file=sys.stderr)
    bmi, heights = mesh_bmi(skins, density), stature(skins)
    sample_dir = Path(config.out) / f"scan-benchmark-{config.sex}-sample"
    sample_dir.mkdir(parents=True, exist_ok=True)
    bench = set(config.bench_indices())
    made = sorted(bench) if config.bench_only else list(range(config.bodies))
    # The draws of each sex are its own (the population's are per body index, as in fit-benchmark).
    sex_stream = SEX_STREAMS[config.sex]
    layout_rng = np.random.default_rng([config.seed, 1, sex_stream])
    # Per density: which bodies are point clouds and mirrored (bench bodies and the rest apart, so
    # that the page's sample holds its share too), and the formats in turn.
    plans = []
    for _name, target in config.densities:
        bench_list = sorted(bench)
        rest = [i for i in range(config.bodies) if i not in bench]
        cloud, mirror = np.zeros(config.bodies, bool), np.zeros(config.bodies, bool)
        for group in (bench_list, rest):
            if group:
                cloud[group] = _assignments(layout_rng, len(group), config.point_cloud_share)
                mirror[group] = _assignments(layout_rng, len(group), config.mirrored_share)
        size = "large" if target >= LARGE_VERTICES else "small"
        plans.append((cloud, mirror, size))
    scans: list[dict] = []
    body_records: list[dict] = []
    contour_seconds: dict[str, list[float]] = {name: [] for name, _ in config.densities}
    write_seconds: list[float] = []
    refusal_source = None
    format_turn = {"mesh": 0, "cloud": 0}
    for i in made:
        body_id = f"b{i:03d}"
        body_rng = np.random.default_rng([config.seed, 2, sex_stream, i])
        posed, pose = pose_body(rig, skins[i], body_rng, config.pose)
        area = float(trimesh.Trimesh(posed, faces, process=False).area)
        surface = SurfaceQueries(posed, faces)
        transforms_joints = _posed_joints(rig, skins[i], pose)
        truth_skin, truth_wrap = f"{body_id}-truth-skin.f32", f"{body_id}-truth-wrap.f32"
        (sample_dir / truth_skin).write_bytes(np.ascontiguousarray(skins[i], dtype="<f4").tobytes())
        (sample_dir / truth_wrap).write_bytes(np.ascontiguousarray(wraps[i], dtype="<f4").tobytes())
        stats = {"age_years": float(bodies.age_years[i]), "bmi": float(bmi[i]), "stature_m": float(heights[i]),
                 "target_bmi": float(bodies.target_bmi[i]), "target_stature_m": float(bodies.target_stature_m[i]),
                 "one_sided": bool(bodies.one_sided[i])}
        body_records.append({"body": body_id, "body_stats": stats, "pose": pose.record(rig),
                             "posed_area_m2": area, "truth_skin": truth_skin, "truth_wrap": truth_wrap})
        for d, (name, target) in enumerate(config.densities):
            scan_rng = np.random.default_rng([config.seed, 3, sex_stream, i, d])
            t0 = time.perf_counter()
            points, triangles, spacing = raw_scan.contour_body(surface, posed, area, target)
            contour_seconds[name].append(time.perf_counter() - t0)
            if i == made[0] and d == min(config.refusal_density, len(config.densities) - 1):
                refusal_source = (points.copy(), triangles.copy(), posed.copy())
            cloud, mirror, size = plans[d]
            point_cloud = bool(cloud[i])
            scan = raw_scan.corrupt(points, triangles, spacing, transforms_joints, posed, point_cloud, scan_rng,
                                    config.corruption)
            choices = CLOUD_FORMATS[size] if point_cloud else MESH_FORMATS[size]
            key = "cloud" if point_cloud else "mesh"
            file_format = choices[(format_turn[key] + int(scan_rng.integers(len(choices)))) % len(choices)]
            format_turn[key] += 1
            frame = draw_frame(scan_rng, bool(mirror[i]))
            node_offset = file_format == "glb" and scan_rng.random() < config.glb_node_offset_share
            scan_id = f"{body_id}-{name}"
            file_name = f"{scan_id}.{scan_files.EXTENSIONS[file_format]}"
            t0 = time.perf_counter()
            _write(sample_dir / file_name, file_format, frame.to_file(scan.points), scan.triangles, frame, node_offset)
            write_seconds.append(time.perf_counter() - t0)
            entry = {"id": scan_id, "body": body_id, "file": file_name, "format": file_format, "density": name,
                     "vertices": int(len(scan.points)), "faces": 0 if scan.triangles is None else int(len(scan.triangles)),
                     "point_cloud": point_cloud, "bench": i in bench, "expect": "body",
                     "units": frame.units, "up": frame.up, "facing_deg": frame.facing_deg, "mirrored": frame.mirrored,
                     "to_file": frame.record(), "glb_node_translation": node_offset,
                     "pose": {k: v for k, v in pose.record(rig).items() if k != "drawn_degrees"},
                     "truth_skin": truth_skin, "truth_wrap": truth_wrap, "body_stats": stats,
                     "grid_spacing_mm": spacing * 1e3, "bytes": (sample_dir / file_name).stat().st_size,
                     **scan.record}
            scans.append(entry)
        print(f"  {body_id} age {stats['age_years']:4.1f} BMI {stats['bmi']:4.1f} {stats['stature_m']:.2f} m: "
              + ", ".join(f"{s['density']} {s['vertices']} v {s['format']}{' points' if s['point_cloud'] else ''}"
                          for s in scans[-len(config.densities):])
              + f" ({time.time() - started:.0f} s)", file=sys.stderr)
    t0 = time.perf_counter()
    refusals = write_refusals(sample_dir, rig, refusal_source, np.random.default_rng([config.seed, 4, sex_stream]))
    timings["refusals_s"] = time.perf_counter() - t0
    timings["contour_s"] = {name: float(np.sum(v)) for name, v in contour_seconds.items()}
    timings["contour_median_s"] = {name: float(np.median(v)) for name, v in contour_seconds.items() if v}
    timings["write_s"] = float(np.sum(write_seconds))
    manifest = {"format": SAMPLE_FORMAT, "sex": config.sex, "seed": config.seed, "vertex_count": int(skins.shape[1]),
                "frame": "file = scale * R @ (F @ x) + t; see training/benchmark/scan_benchmark.py",
                "scans": [_manifest_entry(s) for s in scans] + refusals}
    (sample_dir / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    wall = time.time() - started
    sizes = sum(f.stat().st_size for f in sample_dir.iterdir() if f.is_file())
    report = {
        "format": FORMAT, "sex": config.sex, "command": _command(config),
        "config": _jsonable(dataclasses.asdict(config)),
        "seeds": {"population": config.seed, "layout": [config.seed, 1, sex_stream],
                  "pose": [config.seed, 2, sex_stream, "body"], "scan": [config.seed, 3, sex_stream, "body", "density"],
                  "refusals": [config.seed, 4, sex_stream]},
        "bundle": {"path": str(bundle), "rig": str(bundle / "rig.json"), "density_kg_per_m3": density},
        "versions": _versions(), "wall_seconds": wall, "timings": timings,
        "sample": {"folder": str(sample_dir), "bytes": sizes, "files": len(list(sample_dir.iterdir()))},
        "summary": _summary(scans, refusals),
        "bodies": body_records, "scans": scans, "refusals": refusals,
    }
    out = Path(config.out)
    (out / f"scan-benchmark-{config.sex}.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({"wall_seconds": wall, "sample_bytes": sizes, **report["summary"]}, indent=1))
    return report


def _posed_joints(rig: BundleRig, rest_skin: np.ndarray, pose) -> dict[str, np.ndarray]:
    from training.benchmark.scan_pose import joint_transforms

    rest = rig.joints(rest_skin)
    transforms = joint_transforms(rig.parents, rest, pose.rotations, pose.translation)
    posed = np.einsum("jab,jb->ja", transforms[:, :, :3], rest) + transforms[:, :, 3]
    return {name: posed[j] for j, name in enumerate(rig.names)}


MANIFEST_KEYS = ("id", "body", "file", "format", "density", "vertices", "faces", "point_cloud", "bench", "expect",
                 "units", "up", "facing_deg", "mirrored", "to_file", "glb_node_translation", "pose", "truth_skin",
                 "truth_wrap", "body_stats", "grid_spacing_mm", "holes", "noise_mm", "strays", "floor")


def _manifest_entry(scan: dict) -> dict:
    return {k: scan[k] for k in MANIFEST_KEYS if k in scan}


def _summary(scans: list[dict], refusals: list[dict]) -> dict:
    def count(key: str) -> dict:
        values = [str(s[key]) for s in scans]
        return {v: values.count(v) for v in sorted(set(values))}

    return {"scans": len(scans), "bench_scans": sum(s["bench"] for s in scans), "refusals": len(refusals),
            "point_clouds": sum(s["point_cloud"] for s in scans), "mirrored": sum(s["mirrored"] for s in scans),
            "formats": count("format"), "units": count("units"), "up": count("up"),
            "with_floor": sum(s["floor"] is not None for s in scans),
            "holes": {kind: sum(any(h["kind"].startswith(kind) for h in s["holes"]) for s in scans)
                      for kind in ("soles", "crown", "armpit", "crotch", "patch")},
            "vertices": {d: {"min": min(s["vertices"] for s in scans if s["density"] == d),
                             "max": max(s["vertices"] for s in scans if s["density"] == d)}
                         for d in sorted({s["density"] for s in scans})}}


def _command(config: ScanBenchmarkConfig) -> str:
    parts = ["python -m training scan-benchmark", f"--sex {config.sex}", f"--out {config.out}"]
    if config.bodies != ScanBenchmarkConfig.bodies:
        parts.append(f"--bodies {config.bodies}")
    if config.bench_only:
        parts.append("--bench-only")
    return " ".join(parts)


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


# --- refusal files --------------------------------------------------------------------------

def _boxes(boxes: list[tuple[tuple[float, float, float], tuple[float, float, float]]], max_edge: float):
    import trimesh

    parts = []
    for extents, centre in boxes:
        box = trimesh.creation.box(extents=extents)
        vertices, triangles = trimesh.remesh.subdivide_to_size(box.vertices, box.faces, max_edge)
        parts.append(trimesh.Trimesh(np.asarray(vertices) + centre, triangles, process=False))
    mesh = trimesh.util.concatenate(parts)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def _cut(points: np.ndarray, triangles: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return raw_scan.keep_points(points, triangles, keep)


def refusal_meshes(rig: BundleRig, source: tuple[np.ndarray, np.ndarray, np.ndarray]) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(kind, points, triangles) in the model's frame: things that are no whole body."""
    import trimesh

    points, triangles, posed = source
    dominant = rig.dominant_joints()
    _, nearest = cKDTree(posed).query(points)
    joint = np.array(rig.names)[dominant[nearest]]
    torso = np.isin(joint, ("pelvis", "spine_lower", "spine_middle", "spine_upper"))
    legs = np.isin(joint, ("hip.L", "knee.L", "ankle.L", "hip.R", "knee.R", "ankle.R"))
    top = points[:, 2].max()
    third = points[:, 2] >= top * 2.0 / 3.0
    sphere = trimesh.creation.icosphere(subdivisions=6, radius=top / 2.0)
    sphere_points = np.asarray(sphere.vertices) + [0.0, 0.0, top / 2.0]
    legs_z = 0.45
    chair = _boxes([((0.46, 0.46, 0.04), (0.0, 0.0, legs_z + 0.02))]
                   + [((0.035, 0.035, legs_z), (sx * 0.2, sy * 0.2, legs_z / 2)) for sx in (-1, 1) for sy in (-1, 1)]
                   + [((0.46, 0.035, 0.5), (0.0, 0.21, legs_z + 0.04 + 0.25))], 0.01)
    return [("sphere", sphere_points, np.asarray(sphere.faces, dtype=np.int64)), ("chair", *chair),
            ("torso-alone", *_cut(points, triangles, torso)), ("legs-alone", *_cut(points, triangles, legs)),
            ("third-of-body", *_cut(points, triangles, third))]


REFUSAL_FORMATS = {"sphere": "stl-binary", "chair": "obj", "torso-alone": "ply-binary", "legs-alone": "glb",
                   "third-of-body": "ply-ascii"}


def write_refusals(sample_dir: Path, rig: BundleRig, source, rng: np.random.Generator) -> list[dict]:
    if source is None:
        return []
    out = []
    for kind, points, triangles in refusal_meshes(rig, source):
        noise = rng.uniform(0.0, 2.0)
        normals = raw_scan.vertex_normals(points, triangles)
        points = points + normals * rng.normal(0.0, noise * 1e-3, (len(points), 1))
        frame = draw_frame(rng, False)
        file_format = REFUSAL_FORMATS[kind]
        file_name = f"{kind}.{scan_files.EXTENSIONS[file_format]}"
        scan_files.write_scan(sample_dir / file_name, file_format, frame.to_file(points), triangles)
        out.append({"id": kind, "file": file_name, "format": file_format, "expect": "refuse", "kind": kind,
                    "bench": True, "vertices": int(len(points)), "faces": int(len(triangles)), "point_cloud": False,
                    "units": frame.units, "up": frame.up, "facing_deg": frame.facing_deg, "mirrored": frame.mirrored,
                    "to_file": frame.record(), "noise_mm": float(noise)})
    return out
