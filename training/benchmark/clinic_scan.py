"""A body turned into a registered scan as a clinic would hand it over: noise, another unit,
any turn about the vertical and an offset. The vertices keep the template's order (the
registered-scan fit's input); raw topologies are the raw-scan benchmark's business."""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class ClinicScanConfig:
    # Gaussian noise per coordinate, standard deviation drawn uniformly in this range, mm.
    noise_mm: tuple[float, float] = (0.0, 2.0)
    units: tuple[str, ...] = ("m", "cm", "mm")
    # Offset of the scanner's origin, meters, drawn uniformly in each coordinate.
    offset_m: float = 1.5


UNIT_SCALE = {"m": 1.0, "cm": 100.0, "mm": 1000.0}


@dataclasses.dataclass(frozen=True)
class ClinicScan:
    points: np.ndarray  # (V, 3) in `unit`
    unit: str
    noise_mm: float
    turn_degrees: float
    offset_m: np.ndarray


def clinic_scan(skin: np.ndarray, rng: np.random.Generator, config: ClinicScanConfig = ClinicScanConfig()) -> ClinicScan:
    """skin (V, 3) m, z up -> the scan in the file's unit."""
    noise = rng.uniform(*config.noise_mm)
    turn = rng.uniform(0.0, 360.0)
    unit = str(rng.choice(config.units))
    offset = rng.uniform(-config.offset_m, config.offset_m, 3)
    c, s = np.cos(np.radians(turn)), np.sin(np.radians(turn))
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    noisy = skin + rng.normal(0.0, noise / 1000.0, skin.shape)
    points = (noisy @ rotation.T + offset) * UNIT_SCALE[unit]
    return ClinicScan(points, unit, float(noise), float(turn), offset)


def obj_text(points: np.ndarray, unit: str) -> str:
    """Vertices only, with 0.01 mm resolution in any unit."""
    digits = {"m": 5, "cm": 3, "mm": 2}[unit]
    return "".join(f"v {x:.{digits}f} {y:.{digits}f} {z:.{digits}f}\n" for x, y, z in points)
