"""Training data of one sex: layered subjects, the transfer system, splits, normalization.

``TrainingData(DataConfig)`` builds the layered data (``layered_data.build_layered_data``),
or loads it from ``~/.cache/tailorme/data/layered-<hash>.npz`` (keyed by the population,
wrap and transfer configs, the pipeline's code and the OpenBLAS kernels in use, see
numerics.py; the normalization has its own file keyed by the whole config;
``$TAILORME_CACHE`` moves the cache), factorizes the
volumetric transfer (Eq. 2), splits the subjects (8:1:1 in Cartesian pairs), derives the
measurement definitions from the template and the per-coordinate normalization from
``normalization_samples`` random training pairs. ``batch`` draws quadruplets on the fly.

Cost on the shared 2-core machine (female, 8 subjects): one transfer 4 ms, one measurement
8 ms, so drawing ``batch(split, 16)`` (64 samples) on the fly takes ~0.75 s. A split has
only n² pairs (n = 24 train subjects for N = 40: 576 pairs, 118 MB float32), so by default
``batch`` first tabulates every pair of the split once (X and its measurements, ~12 ms a
pair, 7 s for 576) and then only indexes the table (~10 ms a batch). Splits whose table
would exceed ``pair_table_bytes`` are drawn on the fly.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from training.anatomy.wrap import WrapConfig
from training.data import numerics
from training.data.config import PopulationConfig, TransferConfig
from training.data.measurements import NAMES, define_measurements, indexed_definitions, measure
from training.data.sampler import CartesianSampler, split_subjects
from training.data.transfer import TransferSystem

FORMAT_VERSION = 2  # 2: the template's high-resolution bones are cached too
# Modules of this folder whose code decides the cached arrays (besides anatomy/ and geometry/).
SOURCES = ("body_model", "config", "population", "layered_data", "measurements", "transfer",
           "sampler", "dataset")
CACHE_DIR = Path(os.environ.get("TAILORME_CACHE", Path.home() / ".cache" / "tailorme"))


@dataclasses.dataclass(frozen=True)
class DataConfig:
    """What the training data is built from; hashed into the cache key."""

    sex: str = "female"
    subjects: int = 40
    seed: int = 0
    # Random training pairs (skeleton, tissue) behind the normalization mean and std.
    normalization_samples: int = 256
    # Least std per vertex coordinate, meters: coordinates that hardly vary (the midline x)
    # would otherwise weigh their noise up to 1000x in the normalized L1.
    std_floor_m: float = 0.002
    # Largest in-memory table of all (skeleton, tissue) pairs of a split; 0 = always on the fly.
    # Not part of the data: excluded from the cache key.
    pair_table_bytes: int = 2 * 1024**3

    def population(self) -> PopulationConfig:
        return PopulationConfig(sex=self.sex, subjects=self.subjects, seed=self.seed)

    def layered_key(self) -> str:
        """Hash of what the layered subjects depend on: configs, the pipeline's sources and the
        OpenBLAS kernels (other kernels give other bones, by millimetres: numerics.py)."""
        return _hash({"v": FORMAT_VERSION, "sources": _source_digest(), "blas": numerics.blas_cores(),
                      "population": dataclasses.asdict(self.population()),
                      "wrap": dataclasses.asdict(WrapConfig()),
                      "transfer": dataclasses.asdict(TransferConfig())})

    def key(self) -> str:
        """Hash of the whole data (layered subjects and normalization)."""
        fields = {k: v for k, v in dataclasses.asdict(self).items() if k != "pair_table_bytes"}
        return _hash({"layered": self.layered_key(), **fields})


def _source_digest() -> str:
    """sha256 of the data pipeline's code, so that a changed pipeline never reads a stale cache."""
    data = Path(__file__).parent
    package = data.parent
    files = [data / f"{name}.py" for name in SOURCES] + sorted((package / "anatomy").glob("*.py")) \
        + sorted((package / "geometry").glob("*.py"))
    h = hashlib.sha256()
    for path in files:
        if path.exists():
            h.update(path.name.encode() + path.read_bytes())
    return h.hexdigest()


def _hash(values: dict) -> str:
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:32]


def _save_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Atomic ``np.savez``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz")
    os.close(fd)
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


class TrainingData:
    """Everything the training loop draws from.

    skins, wraps: (N, V, 3) m. wrap_vertices: (W,) ids of the wrap vertices outside E.
    splits: name -> subject ids. x_mean, x_std: (V + W, 3) m. m_mean, m_std: (7,) m.
    """

    def __init__(self, config: DataConfig, cache_dir: str | os.PathLike | None = None):
        from training.data import body_model

        self.config = config
        self.cache_dir = Path(cache_dir) if cache_dir is not None else CACHE_DIR
        self.topology = body_model.topology()
        arrays = self._load_or_build()
        self.skins, self.wraps = arrays["skins"], arrays["wraps"]
        self.template_skin, self.template_wrap = arrays["template_skin"], arrays["template_wrap"]
        # The template's high-resolution skeleton (P, 3), (Q, 3): the bundle's skeleton.json.
        self.template_bones, self.template_bone_faces = arrays["template_bones"], arrays["template_bone_faces"]
        self.definitions = json.loads(str(arrays["definitions"]))
        self._indexed_definitions = indexed_definitions(self.definitions)  # for measure(), thousands of calls
        faces, e_mask = self.topology.faces, self.topology.e_vertex_mask
        self.wrap_vertices = np.flatnonzero(~e_mask)
        self.vertex_count = len(self.template_skin)
        self.system = TransferSystem(self.skins.mean(0), self.wraps.mean(0), faces, e_mask, TransferConfig(),
                                     split_wrap=arrays["split_wrap"])
        self.layers = self.system.layers(self.skins, self.wraps)
        self.splits = split_subjects(config.subjects, config.seed)
        self._tables: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        norm_path = self.cache_dir / "data" / f"normalization-{config.key()}.npz"
        if norm_path.exists():
            with np.load(norm_path) as norm:
                self.x_mean, self.x_std = norm["x_mean"], norm["x_std"]
                self.m_mean, self.m_std = norm["m_mean"], norm["m_std"]
        else:
            self._normalization()
            _save_npz(norm_path, {"x_mean": self.x_mean, "x_std": self.x_std,
                                  "m_mean": self.m_mean, "m_std": self.m_std})

    @property
    def path(self) -> Path:
        """The cached layered subjects, template and measurement definitions."""
        return self.cache_path(self.config, self.cache_dir)

    @staticmethod
    def cache_path(config: DataConfig, cache_dir: Path = CACHE_DIR) -> Path:
        return cache_dir / "data" / f"layered-{config.layered_key()}.npz"

    def _load_or_build(self) -> dict[str, np.ndarray]:
        if self.path.exists():
            with np.load(self.path) as data:
                return dict(data)
        from training.data.layered_data import build_layered_data

        layered = build_layered_data(self.config.population())
        t = layered.template
        definitions = define_measurements(t.skin, t.wrap, t.bone_heads, layered.topology)
        arrays = {"skins": layered.skins.astype(np.float64), "wraps": layered.wraps.astype(np.float64),
                  "split_wrap": layered.carried_wraps.mean(0),
                  "template_skin": t.skin, "template_wrap": t.wrap,
                  "template_bones": t.skeleton.vertices, "template_bone_faces": t.skeleton.faces,
                  "definitions": np.array(json.dumps(definitions))}
        _save_npz(self.path, arrays)
        return arrays

    def _normalization(self) -> None:
        rng = np.random.default_rng(self.config.seed + 7919)
        train = self.splits["train"]
        pairs = rng.choice(train, size=(self.config.normalization_samples, 2))
        x = np.stack([self.sample(int(k), int(m)) for k, m in pairs])
        measured = np.stack([self.measure(s) for s in x])
        self.x_mean = x.mean(0)
        self.x_std = np.maximum(x.std(0), self.config.std_floor_m)
        self.m_mean = measured.mean(0)
        self.m_std = np.maximum(measured.std(0), 1e-4)

    def sampler(self, split: str, rng: np.random.Generator) -> CartesianSampler:
        return CartesianSampler(self.system, self.layers, self.splits[split], self.wrap_vertices, rng)

    def sample(self, skeleton: int, tissue: int) -> np.ndarray:
        """X (V + W, 3) m: the soft tissue of `tissue` on the skeleton of `skeleton`."""
        return self.sampler("train", np.random.default_rng(0)).sample(skeleton, tissue)

    def arm_weight(self) -> np.ndarray:
        """(V + W,) per row of X: the skinning weight on anny's arm bones
        (model.network.ModelConfig.local_arm_length)."""
        from training.data import body_model

        topology = body_model.topology()
        arm = body_model.region_membership(topology.vertex_bone_indices, topology.vertex_bone_weights,
                                           topology.bone_labels, body_model.ARM_BONES)
        return np.concatenate([arm, arm[self.wrap_vertices]])

    def measure(self, x: np.ndarray) -> np.ndarray:
        """(7,) m, order measurements.NAMES, of one sample X (V + W, 3) m."""
        wrap = self.template_wrap.copy()  # only the rows outside E are read
        wrap[self.wrap_vertices] = x[self.vertex_count:]
        values = measure(x[:self.vertex_count], wrap, self._indexed_definitions)
        return np.array([values[name] for name in NAMES])

    def batch(self, split: str, quadruplets: int, rng: np.random.Generator
              ) -> tuple[np.ndarray, np.ndarray]:
        """(x (4q, V + W, 3) float32 m, measurements (4q, 7) float32 normalized).

        Rows are grouped by quadruplet: X_km, X_kn, X_lm, X_ln (loss.SKELETON_PAIRS, SOFT_PAIRS).
        """
        table = self.pair_table(split)
        if table is None:
            sampler = self.sampler(split, rng)
            x = np.concatenate([sampler.quadruplet()[0] for _ in range(quadruplets)])
            m = np.stack([self.measure(s) for s in x])
            return x.astype(np.float32), ((m - self.m_mean) / self.m_std).astype(np.float32)
        xs, ms = table
        n = len(self.splits[split])
        rows = []
        for _ in range(quadruplets):  # the same draws as CartesianSampler.quadruplet
            k, l = rng.choice(n, 2, replace=False)
            m, o = rng.choice(n, 2, replace=False)
            rows += [(k, m), (k, o), (l, m), (l, o)]
        skeleton, tissue = np.array(rows).T
        return xs[skeleton, tissue], ms[skeleton, tissue]

    def pair_table(self, split: str) -> tuple[np.ndarray, np.ndarray] | None:
        """(X (n, n, V + W, 3) float32 m, measurements (n, n, 7) float32 normalized) of all
        pairs [skeleton, tissue] of a split's n subjects, built on first use; None if too big."""
        if split in self._tables:
            return self._tables[split]
        subjects = self.splits[split]
        n, rows = len(subjects), self.vertex_count + len(self.wrap_vertices)
        if n * n * rows * 3 * 4 > self.config.pair_table_bytes:
            return None
        xs = np.empty((n, n, rows, 3), np.float32)
        ms = np.empty((n, n, 7), np.float32)
        for a, k in enumerate(subjects):
            for b, m in enumerate(subjects):
                x = self.sample(int(k), int(m))
                xs[a, b] = x
                ms[a, b] = (self.measure(x) - self.m_mean) / self.m_std
        self._tables[split] = (xs, ms)
        return self._tables[split]
