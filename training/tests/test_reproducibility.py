"""The committed bundle's bones come back bit for bit from the code, and the cache knows its kernels.

The bundle (public/models/) was built with OpenBLAS's SkylakeX kernels and one torch thread.
Other kernels differ in the last bits, and two near-tie decisions of the skeleton
construction (anatomy/skeleton.py: C1's midline ray, the re-centring of crushed finger parts)
turn that into millimetres (docs/model-card.md, reproducibility). The template's
high-resolution bones are where that shows first and they are cheap to rebuild (the
template alone, no subjects), so they stand for the whole data stage here.
"""
from __future__ import annotations

import base64
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from training.data import numerics
from training.data.dataset import DataConfig

ROOT = Path(__file__).resolve().parents[2]
BUNDLE = ROOT / "public" / "models"
KERNELS = "SkylakeX"  # the committed bundle's (an AVX-512 CPU, OPENBLAS_CORETYPE unset)

# Run in a fresh interpreter: OpenBLAS reads OPENBLAS_CORETYPE only when it is loaded.
_TEMPLATE_BONES = """
import json, sys
import numpy as np
from training.data import numerics
from training.data.dataset import DataConfig
from training.data.layered_data import build_template

data_config = DataConfig(**json.loads(sys.argv[1]))
skeleton = build_template(data_config.population()).skeleton
part_of_vertex = np.full(len(skeleton.vertices), -1)
part_of_vertex[skeleton.faces.ravel()] = np.repeat(skeleton.part_of_face, 3)
np.savez(sys.argv[2], vertices=np.ascontiguousarray(skeleton.vertices, "<f4"), faces=skeleton.faces,
         part_of_vertex=part_of_vertex, part_names=np.array(skeleton.part_names))
print(json.dumps(numerics.blas_cores()))
"""


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def template_bones(sex: str, kernels: str, out: Path) -> dict:
    """The sex's template bones as skeleton.json stores them, built in a subprocess under
    OpenBLAS's `kernels` with one thread, from the committed bundle's own data config."""
    data_config = json.loads((BUNDLE / sex / "model.json").read_text())["training"]["data_config"]
    env = {**os.environ, "OPENBLAS_CORETYPE": kernels, "OMP_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    done = subprocess.run([sys.executable, "-c", _TEMPLATE_BONES, json.dumps(data_config), str(out)],
                          env=env, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-4000:]
    with np.load(out) as arrays:
        result = dict(arrays)
    result["blas_cores"] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def committed_bones(sex: str) -> tuple[np.ndarray, np.ndarray]:
    stored = json.loads((BUNDLE / sex / "skeleton.json").read_text())
    vertices = np.frombuffer(base64.b64decode(stored["vertices_f32_base64"]), "<f4").reshape(-1, 3)
    key = "faces_u16_base64" if "faces_u16_base64" in stored else "faces_i32_base64"
    faces = np.frombuffer(base64.b64decode(stored[key]), "<u2" if key.endswith("u16_base64") else "<i4")
    return vertices, faces.reshape(-1, 3)


def differences(built: dict, committed: np.ndarray) -> str:
    """'' when equal, else which parts moved and by how much."""
    vertices = built["vertices"]
    if vertices.shape != committed.shape:
        return f"{len(vertices)} bone vertices built, {len(committed)} committed"
    moved = np.linalg.norm(vertices.astype(np.float64) - committed, axis=1)
    # Bits, not values: skeleton.json stores the float32 bytes.
    changed = np.flatnonzero((vertices.view(np.uint32) != committed.view(np.uint32)).any(1))
    if not changed.size:
        return ""
    names = built["part_names"]
    parts = {}
    for v in changed:
        part = str(names[built["part_of_vertex"][v]]) if built["part_of_vertex"][v] >= 0 else "?"
        parts[part] = max(parts.get(part, 0.0), moved[v] * 1e3)
    worst = sorted(parts.items(), key=lambda item: -item[1])
    listed = ", ".join(f"{name} {mm:.3g} mm" for name, mm in worst[:12])
    return (f"{len(changed)} of {len(vertices)} bone vertices differ from skeleton.json, up to "
            f"{moved.max() * 1e3:.3g} mm, in {len(parts)} parts: {listed}")


@pytest.mark.skipif("avx512f" not in _cpu_flags(),
                    reason="the committed bundle was built with OpenBLAS's SkylakeX kernels, which need an "
                           "AVX-512 CPU (no avx512f in /proc/cpuinfo): other kernels give other last bits")
@pytest.mark.parametrize("sex", ["female", "male"])
def test_template_bones_match_the_committed_skeleton_json(sex, tmp_path):
    built = template_bones(sex, KERNELS, tmp_path / "bones.npz")
    assert built["blas_cores"] == {"numpy": KERNELS, "scipy": KERNELS}, \
        f"OpenBLAS did not take OPENBLAS_CORETYPE={KERNELS}: {built['blas_cores']}"
    vertices, faces = committed_bones(sex)
    assert np.array_equal(built["faces"], faces), "the bone triangulation differs from skeleton.json"
    problem = differences(built, vertices)
    assert not problem, problem


def test_the_layered_cache_key_names_the_blas_kernels(monkeypatch):
    config = DataConfig()
    monkeypatch.setattr(numerics, "blas_cores", lambda: {"numpy": "SkylakeX", "scipy": "SkylakeX"})
    skylake = config.layered_key(), config.key()
    monkeypatch.setattr(numerics, "blas_cores", lambda: {"numpy": "Haswell", "scipy": "Haswell"})
    haswell = config.layered_key(), config.key()
    assert skylake[0] != haswell[0] and skylake[1] != haswell[1]


def test_the_numeric_environment_reports_this_process():
    env = numerics.environment()
    assert set(env["openblas_core"]) == {"numpy", "scipy"}
    assert all(core is None or isinstance(core, str) and core for core in env["openblas_core"].values())
    assert env["OPENBLAS_CORETYPE"] == os.environ.get("OPENBLAS_CORETYPE")
    json.dumps(env)  # it goes to the logs as JSON
