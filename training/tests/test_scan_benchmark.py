"""The raw-scan benchmark's scans: a tiny run (two bodies, two low densities) read back with
small readers of the formats written here, against the truth it records."""
from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest

from training.benchmark import raw_scan
from training.benchmark.raw_scan import CorruptionConfig, SurfaceQueries
from training.benchmark.scan_benchmark import FileFrame, ScanBenchmarkConfig, file_frame_of, run_scan_benchmark
from training.benchmark.scan_pose import apply_pose, read_bundle_rig

BUNDLE = Path(__file__).resolve().parents[2] / "public" / "models" / "female"


# --- readers, as src/scan/raw/ reads these formats ------------------------------------------

def read_obj(data: bytes) -> tuple[np.ndarray, np.ndarray | None]:
    points, faces = [], []
    for line in data.decode().splitlines():
        parts = line.split()
        if parts and parts[0] == "v":
            points.append([float(v) for v in parts[1:4]])
        elif parts and parts[0] == "f":
            faces.append([int(v.split("/")[0]) - 1 for v in parts[1:4]])
    return np.array(points), (np.array(faces) if faces else None)


def read_ply(data: bytes) -> tuple[np.ndarray, np.ndarray | None]:
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    assert header[0] == "ply"
    kind = header[1].split()[1]
    counts = {line.split()[1]: int(line.split()[2]) for line in header if line.startswith("element")}
    n, f = counts["vertex"], counts.get("face", 0)
    if kind == "ascii":
        rows = data[end:].decode().split("\n")
        points = np.array([[float(v) for v in row.split()] for row in rows[:n]])
        faces = np.array([[int(v) for v in row.split()[1:]] for row in rows[n:n + f]]) if f else None
        assert all(not row.strip() for row in rows[n + f:])
        return points, faces
    assert kind == "binary_little_endian"
    points = np.frombuffer(data, "<f4", 3 * n, end).reshape(n, 3).astype(np.float64)
    rows = np.frombuffer(data, [("n", "u1"), ("c", "<i4", (3,))], f, end + 12 * n)
    assert len(data) == end + 12 * n + 13 * f and (rows["n"] == 3).all()
    return points, (rows["c"].astype(np.int64) if f else None)


def read_stl(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    assert not data[:5].lower().startswith(b"solid")
    (count,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * count
    rows = np.frombuffer(data, [("normal", "<f4", (3,)), ("c", "<f4", (3, 3)), ("a", "<u2")], count, 84)
    corners = rows["c"].reshape(-1, 3).astype(np.float64)
    points, faces = np.unique(corners, axis=0, return_inverse=True)  # the reader welds equal corners
    return points, faces.reshape(-1, 3)


def read_glb(data: bytes) -> tuple[np.ndarray, np.ndarray | None]:
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and total == len(data)
    json_length, json_type = struct.unpack_from("<I4s", data, 12)
    assert json_type == b"JSON" and json_length % 4 == 0
    doc = json.loads(data[20:20 + json_length])
    bin_length, bin_type = struct.unpack_from("<I4s", data, 20 + json_length)
    assert bin_type == b"BIN\0"
    binary = data[28 + json_length:28 + json_length + bin_length]
    assert doc["asset"]["version"] == "2.0"
    node = doc["nodes"][doc["scenes"][doc["scene"]]["nodes"][0]]
    primitive = doc["meshes"][node["mesh"]]["primitives"][0]
    position = doc["accessors"][primitive["attributes"]["POSITION"]]
    assert position["componentType"] == 5126 and position["type"] == "VEC3"
    view = doc["bufferViews"][position["bufferView"]]
    points = np.frombuffer(binary, "<f4", 3 * position["count"], view["byteOffset"]).reshape(-1, 3).astype(np.float64)
    points = points + np.array(node.get("translation", [0.0, 0.0, 0.0]))
    if primitive.get("mode", 4) == 0:
        return points, None
    assert primitive["mode"] == 4
    indices = doc["accessors"][primitive["indices"]]
    assert indices["componentType"] == 5125
    faces = np.frombuffer(binary, "<u4", indices["count"], doc["bufferViews"][indices["bufferView"]]["byteOffset"])
    return points, faces.reshape(-1, 3).astype(np.int64)


READERS = {"obj": read_obj, "ply-binary": read_ply, "ply-ascii": read_ply, "stl-binary": read_stl, "glb": read_glb}


# --- the tiny run ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("scan-benchmark")
    config = ScanBenchmarkConfig(sex="female", out=out, bundle=BUNDLE, bodies=2, bench_bodies=2,
                                 densities=(("6k", 6000), ("12k", 12000)))
    report = run_scan_benchmark(config)
    sample = out / "scan-benchmark-female-sample"
    manifest = json.loads((sample / "manifest.json").read_text())
    return report, manifest, sample


@pytest.fixture(scope="module")
def rig():
    return read_bundle_rig(BUNDLE / "rig.json")


@pytest.fixture(scope="module")
def faces():
    from training.data import body_model

    return body_model.topology().faces


def read_scan(sample: Path, entry: dict) -> tuple[np.ndarray, np.ndarray | None]:
    return READERS[entry["format"]]((sample / entry["file"]).read_bytes())


def in_model_frame(entry: dict, points: np.ndarray) -> np.ndarray:
    """The manifest's to_file undone: x = F R^T (file - t) / scale."""
    rotation, scale, mirrored, translation = file_frame_of(entry["to_file"])
    x = ((points - translation) / scale) @ rotation
    return x * [-1.0, 1.0, 1.0] if mirrored else x


def posed_truth(sample: Path, entry: dict, rig) -> np.ndarray:
    truth = np.fromfile(sample / entry["truth_skin"], "<f4").reshape(-1, 3).astype(np.float64)
    return apply_pose(rig, truth, np.array(entry["pose"]["rotations"]), np.array(entry["pose"]["translation"]))


def body_scans(manifest: dict) -> list[dict]:
    return [s for s in manifest["scans"] if s["expect"] == "body"]


def test_the_manifest_lists_files_that_parse_with_the_counts_it_gives(tiny_run):
    report, manifest, sample = tiny_run
    assert manifest["format"] == "tailorme-scan-benchmark-sample/1" and manifest["vertex_count"] == 13348
    scans = body_scans(manifest)
    assert len(scans) == 4 and report["summary"]["scans"] == 4
    for entry in manifest["scans"]:
        points, faces = read_scan(sample, entry)
        assert np.isfinite(points).all()
        assert (faces is None) == entry["point_cloud"]
        if faces is not None:
            assert len(faces) == entry["faces"] and faces.min() >= 0 and faces.max() < len(points)
        if entry["format"] != "stl-binary":
            assert len(points) == entry["vertices"]
    for entry in scans:
        truth = np.fromfile(sample / entry["truth_skin"], "<f4")
        wrap = np.fromfile(sample / entry["truth_wrap"], "<f4")
        assert truth.size == wrap.size == 3 * 13348
        assert abs(truth.reshape(-1, 3)[:, 2].min()) < 2e-3  # standing on the ground (the skeleton layer's)
        assert abs(entry["body_stats"]["stature_m"] - np.ptp(truth.reshape(-1, 3)[:, 2])) < 1e-4


def test_units_axes_and_pose_as_recorded_give_back_the_posed_body(tiny_run, rig, faces):
    _, manifest, sample = tiny_run
    for entry in body_scans(manifest):
        points = in_model_frame(entry, read_scan(sample, entry)[0])
        posed = posed_truth(sample, entry, rig)
        distance = SurfaceQueries(posed, faces).unsigned(points, 1.0)
        # The body's points (all but the floor and the strays, a few percent) lie on the posed
        # truth within the noise and the grid's rounding of curved skin (a chord's sag, about a
        # twentieth of the spacing on a limb at these coarse test grids).
        sigma, spacing = entry["noise_mm"] * 1e-3, entry["grid_spacing_mm"] * 1e-3
        near = distance < 4 * sigma + 2e-3
        body = entry["vertices"] - (entry["floor"] or {}).get("vertices", 0) - entry["strays"]["points"]
        assert near.sum() > 0.95 * body, (entry["id"], near.sum(), body)
        assert np.median(distance) < 0.7 * sigma + max(0.5e-3, 0.05 * spacing), entry["id"]
        # The same scan against the body in its rest pose: the pose it was given shows.
        rest = np.fromfile(sample / entry["truth_skin"], "<f4").reshape(-1, 3).astype(np.float64)
        rest_distance = SurfaceQueries(rest, faces).unsigned(points[near], 1.0)
        assert np.percentile(rest_distance, 95) > np.percentile(distance[near], 95) + 5e-3, entry["id"]


def test_the_pose_lies_in_a_scanners_range(tiny_run, rig):
    _, manifest, _ = tiny_run
    for entry in body_scans(manifest):
        rotations = np.array(entry["pose"]["rotations"]).reshape(-1, 3)
        degrees = np.degrees(np.linalg.norm(rotations, axis=1))
        for side in "LR":
            assert 5.0 - 1e-6 <= degrees[rig.joint(f"shoulder.{side}")] <= 25.0 + 1e-6
            assert degrees[rig.joint(f"elbow.{side}")] <= 15.0 + 1e-6
            assert degrees[rig.joint(f"hip.{side}")] <= 8.0 + 1e-6
        assert degrees[rig.joint("pelvis")] == 0.0


def test_no_scan_vertex_lies_on_a_template_vertex(tiny_run, rig):
    from scipy.spatial import cKDTree

    _, manifest, sample = tiny_run
    for entry in body_scans(manifest):
        points = in_model_frame(entry, read_scan(sample, entry)[0])
        gap, _ = cKDTree(posed_truth(sample, entry, rig)).query(points)
        assert gap.min() > 1e-4, entry["id"]


def test_the_refusal_files_are_there(tiny_run):
    _, manifest, sample = tiny_run
    refusals = {s["kind"]: s for s in manifest["scans"] if s["expect"] == "refuse"}
    assert set(refusals) == {"sphere", "chair", "torso-alone", "legs-alone", "third-of-body"}
    for entry in refusals.values():
        assert entry["bench"] and (sample / entry["file"]).exists()
    # The torso alone reaches neither the floor nor the head.
    torso = in_model_frame(refusals["torso-alone"], read_scan(sample, refusals["torso-alone"])[0])
    whole = in_model_frame(refusals["third-of-body"], read_scan(sample, refusals["third-of-body"])[0])
    assert torso[:, 2].min() > 0.3 and torso[:, 2].max() < whole[:, 2].max() - 0.15


def test_sole_holes_remove_the_soles_and_nothing_else_there(tiny_run, rig, faces):
    _, manifest, sample = tiny_run
    entry = body_scans(manifest)[0]
    posed = posed_truth(sample, entry, rig)
    surface = SurfaceQueries(posed, faces)
    area = float(np.linalg.norm(np.cross(posed[faces[:, 1]] - posed[faces[:, 0]],
                                         posed[faces[:, 2]] - posed[faces[:, 0]]), axis=1).sum() / 2)
    body, triangles, spacing = raw_scan.contour_body(surface, posed, area, 12000)
    assert (body[:, 2] < 0.01).sum() > 20  # the contour has soles to take away
    config = CorruptionConfig(sole_probability=1.0, crown_probability=0.0, armpit_probability=0.0,
                              crotch_probability=0.0, patches=(0, 0), floor_probability=0.0)
    joints = {name: np.zeros(3) for name in rig.names}
    scan = raw_scan.corrupt(body, triangles, spacing, joints, posed, False, np.random.default_rng(3), config)
    height = scan.record["holes"][0]["below_z_m"]
    kept = scan.points[scan.labels == raw_scan.BODY]
    assert scan.record["holes"][0]["kind"] == "soles"
    # Noise may carry a point across the cut, by a few of its standard deviations at most.
    assert (kept[:, 2] < height - 4 * scan.record["noise_mm"] * 1e-3 - 1e-6).sum() == 0
    assert kept[:, 2].max() > 1.0


def test_the_file_frame_goes_there_and_back():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(10, 3))
    for up in ("y", "z"):
        for mirrored in (False, True):
            frame = FileFrame("mm", up, 137.0, mirrored, np.array([10.0, -20.0, 30.0]))
            assert np.allclose(frame.from_file(frame.to_file(x)), x)
            entry = {"to_file": frame.record()}
            assert np.allclose(in_model_frame(entry, frame.to_file(x)), x)
    up = FileFrame("m", "y", 0.0, False, np.zeros(3)).to_file(np.array([[0.0, -1.0, 2.0]]))
    assert np.allclose(up, [[0.0, 2.0, 1.0]])  # z up becomes y up, the front (-y) becomes +z


def test_the_command_line_sets_the_config():
    from training.cli import config_of

    _, config = config_of(["scan-benchmark", "--sex", "male", "--bodies", "12", "--densities", "20000,1000000",
                           "--bench-only"])
    assert config.sex == "male" and config.bodies == 12 and config.bench_only
    assert config.densities == (("20k", 20000), ("1M", 1000000))
    assert ScanBenchmarkConfig().seed not in (0, 20261224)
