"""The numeric environment the data is computed in: BLAS kernels, torch's CPU code path, versions.

The layered data is not bitwise the same under every BLAS kernel: OpenBLAS picks its kernels
per CPU at load time (or as ``OPENBLAS_CORETYPE`` says), and scipy's sparse solve in
``geometry.operators.diffused_vertex_normals`` differs in the last bits between e.g. its
Haswell and SkylakeX kernels. Two near-tie decisions of the skeleton construction turn those
bits into millimetres (docs/model-card.md, reproducibility), so the kernels are part of the
layered-data cache key (``blas_cores``) and printed by ``export`` and ``build``.
"""
from __future__ import annotations

import ctypes
import glob
import importlib.util
import os
from pathlib import Path

# The wheels' OpenBLAS builds prefix their symbols (scipy-openblas32 / -64); a system or conda
# OpenBLAS exports the plain name.
_CORENAME_SYMBOLS = ("scipy_openblas_get_corename", "scipy_openblas_get_corename64_", "openblas_get_corename")


def _package_dir(name: str) -> Path | None:
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations)))


def _openblas_libraries(package: str) -> list[str]:
    """OpenBLAS shared libraries vendored with a package's wheel (``<package>.libs/``)."""
    folder = _package_dir(package)
    if folder is None:
        return []
    return sorted(glob.glob(str(folder.parent / f"{package}.libs" / "*openblas*.so*")))


def _corename_by_ctypes(path: str) -> str | None:
    # dlopen of a library the process already loaded returns that same copy, so this reads the
    # kernels scipy or numpy run with; a copy loaded here first picks them the same way.
    try:
        library = ctypes.CDLL(path)
    except OSError:
        return None
    for symbol in _CORENAME_SYMBOLS:
        function = getattr(library, symbol, None)
        if function is not None:
            function.restype = ctypes.c_char_p
            name = function()
            return name.decode() if name else None
    return None


def _corenames_by_threadpoolctl() -> dict[str, str | None]:
    """Core names per package from threadpoolctl, which sees only the libraries already loaded."""
    import numpy  # noqa: F401  (loads numpy's OpenBLAS)
    import scipy.linalg  # noqa: F401  (loads scipy's)
    from threadpoolctl import threadpool_info

    found: dict[str, str | None] = {}
    for entry in threadpool_info():
        if entry.get("internal_api") != "openblas":
            continue
        path = entry.get("filepath", "")
        for package in ("numpy", "scipy"):
            if f"{os.sep}{package}.libs{os.sep}" in path:
                found[package] = entry.get("architecture")
    return found


def blas_cores() -> dict[str, str | None]:
    """The OpenBLAS kernel family ("SkylakeX", "Haswell", ...) numpy's and scipy's OpenBLAS
    run with; None where it cannot be told (another BLAS, or a library without the query)."""
    cores: dict[str, str | None] = {}
    if importlib.util.find_spec("threadpoolctl") is not None:
        try:
            cores = _corenames_by_threadpoolctl()
        except Exception:  # an old threadpoolctl without the fields: fall back to asking the library
            cores = {}
    for package in ("numpy", "scipy"):
        if cores.get(package) is None:
            names = [_corename_by_ctypes(path) for path in _openblas_libraries(package)]
            cores[package] = next((n for n in names if n), None)
    return {package: cores[package] for package in ("numpy", "scipy")}


def torch_cpu_capability() -> str | None:
    """The vectorized code path torch's CPU kernels dispatch to ("AVX512", "AVX2", ...)."""
    if importlib.util.find_spec("torch") is None:
        return None
    import torch

    try:
        return str(torch.backends.cpu.get_cpu_capability())
    except AttributeError:
        return None


def environment() -> dict:
    """The numeric environment, for logs (no bundle or report file holds it)."""
    import numpy
    import scipy

    return {"openblas_core": blas_cores(), "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
            "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"), "torch_cpu_capability": torch_cpu_capability(),
            "numpy": numpy.__version__, "scipy": scipy.__version__}
