"""The browser's scan fit, step for step, over the bundle's own ONNX graphs (onnxruntime).

The page imports a registered scan (units from its extent, mirror test, rigid alignment onto
the mean skin: src/scan/importScan.ts), starts from the skin encoder and the start steps
(src/fit/fitModel.ts), runs Adam in sigma units with backtracking (src/fit/fitLoop.ts) and
re-places the scan onto the fitted skin between fits (src/fit/scanFit.ts). This module is that
algorithm in numpy, on the same graphs, so that a benchmark run here measures what a clinician
gets in the browser; the page half of the benchmark (scripts/bench-fit.mjs) checks that the two
agree. float64 where the browser keeps float64 (Adam's moments, the rigid transforms), float32
where the graphs take it.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

# The page's stopping rules and Adam settings (src/fit/fitLoop.ts BROWSER_FIT, src/fit/adam.ts).
LATENT_LIMIT_SIGMAS = 6.0  # src/model/latentSpace.ts
SOLE_BAND_M = 0.01  # src/scan/rigidAlignment.ts
UNITS = (("m", 1.0), ("cm", 0.01), ("mm", 0.001))
PERSON_HEIGHT_M = (0.8, 2.6)  # src/scan/scanUnits.ts


@dataclasses.dataclass(frozen=True)
class FitSettings:
    learning_rate: float = 0.075
    beta1: float = 0.5
    beta2: float = 0.5
    weight_decay: float = 7.5e-5
    epsilon: float = 1e-8
    # Objective evaluations per fit. The step after evaluation e is lr x (1 - (e + 1) / max_steps):
    # it falls to zero by the last, so the fit settles where it ends instead of wandering
    # with Adam's sign-like steps, and a scan moved or turned by a rounding error fits to the
    # same body (no stop on a small improvement either, a threshold such a rounding can cross).
    max_steps: int = 30
    min_relative_improvement: float = 0.0
    max_relative_rise: float = 0.10
    # A rise above the best goes back to the best code with half the step, this often at most.
    max_step_halvings: int = 6
    # The step falls linearly to zero over max_steps (the browser's loop; False: constant).
    falling_step: bool = True
    # After every step each entry is clamped to ±this (None: unbounded; fit_scan: the latent range).
    bound: float | None = None
    # Re-alignments of the scan onto the fitted skin, each followed by a fit (scanFit.ts).
    placement_rounds: int = 8


@dataclasses.dataclass
class AdamState:
    step: int
    m: np.ndarray
    v: np.ndarray

    @staticmethod
    def fresh(size: int) -> "AdamState":
        return AdamState(0, np.zeros(size), np.zeros(size))


def adam_step(params: np.ndarray, gradient: np.ndarray, state: AdamState, lr: float, s: FitSettings) -> np.ndarray:
    """One Adam update as torch.optim.Adam (L2 weight decay added to the gradient); float32 out."""
    state.step += 1
    g = gradient.astype(np.float64) + s.weight_decay * params.astype(np.float64)
    state.m = s.beta1 * state.m + (1 - s.beta1) * g
    state.v = s.beta2 * state.v + (1 - s.beta2) * g * g
    m_hat = state.m / (1 - s.beta1 ** state.step)
    v_hat = state.v / (1 - s.beta2 ** state.step)
    return (params.astype(np.float64) - lr * m_hat / (np.sqrt(v_hat) + s.epsilon)).astype(np.float32)


@dataclasses.dataclass
class LoopResult:
    code: np.ndarray  # the best code seen, sigma units
    loss: float
    steps: int  # objective evaluations
    stop_reason: str  # converged | step-size | max-steps | diverged
    step_halvings: int
    losses: list[float]


def _decay(evaluation: int, s: FitSettings) -> float:
    return 1.0 - (evaluation + 1) / s.max_steps if s.falling_step else 1.0


def _clamp(code: np.ndarray, s: FitSettings) -> np.ndarray:
    return code if s.bound is None else np.clip(code, -s.bound, s.bound).astype(np.float32)


def fit_loop(initial: np.ndarray, objective, s: FitSettings) -> LoopResult:
    """Adam with backtracking and a falling step (fitLoop.ts): a loss more than
    max_relative_rise above the best returns to the best code with a fresh Adam state and half
    the step, because Adam's first steps are sign-like and overshoot from a close start."""
    code = initial.astype(np.float32).copy()
    state, lr, halvings = AdamState.fresh(len(code)), s.learning_rate, 0
    best, best_loss, best_gradient = code.copy(), np.inf, None
    previous, losses, reason = np.inf, [], "max-steps"
    for evaluation in range(s.max_steps):
        loss, gradient = objective(code)
        losses.append(loss)
        if np.isfinite(loss) and loss < best_loss:
            best, best_loss, best_gradient = code.copy(), loss, gradient.copy()
        if not np.isfinite(loss) or loss > best_loss * (1 + s.max_relative_rise):
            if best_gradient is None:
                reason = "diverged"
                break
            if halvings == s.max_step_halvings:
                reason = "step-size"
                break
            halvings, lr = halvings + 1, lr / 2
            code, state, previous = best.copy(), AdamState.fresh(len(code)), best_loss
            code = _clamp(adam_step(code, best_gradient, state, lr * _decay(evaluation, s), s), s)
            continue
        improvement = (previous - loss) / previous
        if 0 <= improvement < s.min_relative_improvement:
            reason = "converged"
            break
        previous = loss
        if evaluation + 1 < s.max_steps:
            code = _clamp(adam_step(code, gradient, state, lr * _decay(evaluation, s), s), s)
    return LoopResult(best, float(best_loss), len(losses), reason, halvings, losses)


# --- rigid placement (src/scan/rigidAlignment.ts, scanUnits.ts, importScan.ts) ---------------

@dataclasses.dataclass(frozen=True)
class Rigid:
    rotation: np.ndarray  # (3, 3)
    translation: np.ndarray  # (3,)

    def apply(self, points: np.ndarray) -> np.ndarray:
        return (points.astype(np.float64) @ self.rotation.T + self.translation).astype(np.float32)

    def after(self, first: "Rigid") -> "Rigid":
        """self ∘ first."""
        return Rigid(self.rotation @ first.rotation, self.rotation @ first.translation + self.translation)


IDENTITY = Rigid(np.eye(3), np.zeros(3))


def kabsch(source: np.ndarray, target: np.ndarray) -> Rigid:
    """The proper rotation and translation taking source (N, 3) onto target, least squares."""
    s, t = source.astype(np.float64), target.astype(np.float64)
    cs, ct = s.mean(0), t.mean(0)
    u, _, vt = np.linalg.svd((s - cs).T @ (t - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rotation = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return Rigid(rotation, ct - rotation @ cs)


def align_to_skin(source: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, Rigid]:
    """Kabsch rotation, centroid across (x, y), soles at the reference's soles (z up)."""
    transform = kabsch(source, reference)
    turned = source.astype(np.float64) @ transform.rotation.T
    lowest = reference[:, 2].min()
    w = 1 - (reference[:, 2] - lowest) / SOLE_BAND_M
    keep = w > 0
    ref = (w[keep] * reference[keep, 2]).sum() / w[keep].sum()
    pts = (w[keep] * turned[keep, 2]).sum() / w[keep].sum()
    transform = Rigid(transform.rotation, np.array([*transform.translation[:2], ref - pts]))
    return transform.apply(source), transform


def guess_unit(points: np.ndarray) -> tuple[str, float]:
    """The unit whose height along the longest principal axis is a person's."""
    centred = points.astype(np.float64) - points.mean(0)
    axis = np.linalg.eigh(centred.T @ centred)[1][:, -1]
    extent = float(np.ptp(centred @ axis))
    for unit, to_meters in UNITS:
        if PERSON_HEIGHT_M[0] <= extent * to_meters <= PERSON_HEIGHT_M[1]:
            return unit, to_meters
    raise ValueError(f"the scan is {extent:.4g} units tall, no person's height in m, cm or mm")


def rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(((a.astype(np.float64) - b) ** 2).sum(1).mean()))


# --- the bundle's graphs -----------------------------------------------------------------

class BundleModel:
    """The ONNX graphs of one sex's bundle (public/models/<sex>), one CPU thread as the page."""

    def __init__(self, bundle: Path, threads: int = 1):
        import onnxruntime as ort

        self.bundle = Path(bundle)
        self.info = json.loads((self.bundle / "model.json").read_text())
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        session = lambda name: ort.InferenceSession(str(self.bundle / self.info["files"][name]), options,
                                                     providers=["CPUExecutionProvider"])
        self.decoder, self.fit, self.encoder = session("decoder"), session("fit"), session("skin_encoder")
        self.start_step = session("start_step") if "start_step" in self.info["files"] else None
        self.start_steps = int((self.info.get("start_step") or {}).get("steps", 0))
        self.vertex_count = int(self.info["vertex_count"])
        self.mean = np.array([l["mean"] for l in self.info["latents"]], np.float32)
        self.sigma = np.array([l["sigma"] for l in self.info["latents"]], np.float32)
        decoder = self.info["decoder"]
        self._part = {decoder["part_input"]: np.array(decoder["parts"]["both"], np.int64)}
        self._code_input = next(i.name for i in self.decoder.get_inputs() if i.name != decoder["part_input"])
        self.mean_skin = self.decode(np.array(self.info["mean_code"], np.float32))[:self.vertex_count]

    def decode(self, code: np.ndarray) -> np.ndarray:
        """(2V, 3) skin rows then the full wrap."""
        out = self.decoder.run(None, {self._code_input: code[None].astype(np.float32), **self._part})[0]
        return out.reshape(2 * self.vertex_count, 3)

    def loss_and_gradient(self, code: np.ndarray, target: np.ndarray, weights: np.ndarray) -> tuple[float, np.ndarray]:
        loss, gradient = self.fit.run(["loss", "gradient"], {
            "z": code[None].astype(np.float32), "target_skin": target[None].astype(np.float32),
            "weights": weights[None].astype(np.float32)})
        return float(loss[0]), gradient[0]

    def start(self, skin: np.ndarray) -> tuple[np.ndarray, float]:
        """The start code (least skin L1 among the encoder's and each start step's) and the
        encoder's own skin L1 (m), as fitModel.ts."""
        skin32 = skin[None].astype(np.float32)
        code = self.encoder.run(None, {self.encoder.get_inputs()[0].name: skin32})[0][0]
        if self.start_step is None or self.start_steps == 0:
            return code, float("nan")
        best, best_loss, encoder_loss = code, np.inf, np.nan
        for i in range(self.start_steps + 1):
            decoded = self.decode(code)
            loss = float(np.abs(decoded[:self.vertex_count].astype(np.float64) - skin).mean())
            if i == 0:
                encoder_loss = loss
            if loss < best_loss:
                best, best_loss = code, loss
            if i == self.start_steps:
                break
            code = self.start_step.run(["z_next"], {"skin": skin32, "vertices": decoded[None],
                                                    "z": code[None].astype(np.float32)})[0][0]
        return best, encoder_loss


@dataclasses.dataclass
class ImportedScan:
    skin: np.ndarray  # (V, 3) m, aligned to the mean skin
    unit: str
    mirrored: bool
    placement: Rigid  # from the file's coordinates in meters (mirrored back) to `skin`


def import_scan(points: np.ndarray, model: BundleModel) -> ImportedScan:
    """Units, mirror test and alignment of a registered scan (importScan.ts)."""
    unit, to_meters = guess_unit(points)
    meters = points.astype(np.float64) * to_meters
    meters = meters.astype(np.float32)
    mean = model.mean_skin
    proper = rms(kabsch(meters, mean).apply(meters), mean)
    mirror = meters * np.array([-1, 1, 1], np.float32)
    mirrored = rms(kabsch(mirror, mean).apply(mirror), mean) < proper
    aligned, transform = align_to_skin(mirror if mirrored else meters, mean)
    return ImportedScan(aligned, unit, mirrored, transform)


@dataclasses.dataclass
class ScanFitResult:
    code: np.ndarray
    decoded: np.ndarray  # (2V, 3)
    scan_skin: np.ndarray  # the scan as fitted, model frame
    placement_rounds: int
    encoder_mae_mm: float
    start_mae_mm: float
    mae_mm: float  # the panel's skin error: fit.onnx's loss on scan_skin
    steps: int
    step_halvings: int
    stop_reason: str


def fit_scan(model: BundleModel, scan_skin: np.ndarray, s: FitSettings = FitSettings()) -> ScanFitResult:
    """scanFit.ts: start, fit, then re-place the scan onto the fitted skin and fit again while
    that lowers the error; the code is kept inside ±LATENT_LIMIT_SIGMAS."""
    n = model.vertex_count
    weights = np.ones(n, np.float32)
    limit = LATENT_LIMIT_SIGMAS * (1 - 1e-6)

    def fit_at(target: np.ndarray, initial: np.ndarray):
        def objective(units: np.ndarray):
            loss, gradient = model.loss_and_gradient(model.mean + model.sigma * units, target, weights)
            return loss, model.sigma * gradient
        # The search stays inside the range (scanFit.ts): clamped only afterwards, a fit that
        # wandered out came back worse than its start.
        start = np.clip((initial - model.mean) / model.sigma, -limit, limit).astype(np.float32)
        result = fit_loop(start, objective, dataclasses.replace(s, bound=limit))
        code = (model.mean + model.sigma * result.code).astype(np.float32)
        return result, code, model.decode(code)

    start, encoder_loss = model.start(scan_skin)
    result, code, decoded = fit_at(scan_skin, start)
    start_loss = result.losses[0]
    best = dict(result=result, code=code, decoded=decoded, target=scan_skin)
    steps, halvings, kept = result.steps, result.step_halvings, 0
    for round_ in range(1, s.placement_rounds + 1):
        aligned, _ = align_to_skin(best["target"], best["decoded"][:n])
        restart, _ = model.start(aligned)
        previous_loss = model.loss_and_gradient(best["code"], aligned, weights)[0]
        restart_loss = model.loss_and_gradient(restart, aligned, weights)[0]
        result, code, decoded = fit_at(aligned, restart if restart_loss < previous_loss else best["code"])
        steps, halvings = steps + result.steps, halvings + result.step_halvings
        if not result.loss < best["result"].loss:
            break
        best, kept = dict(result=result, code=code, decoded=decoded, target=aligned), round_
    return ScanFitResult(best["code"], best["decoded"], best["target"], kept, 1000 * encoder_loss,
                         1000 * start_loss, 1000 * best["result"].loss, steps, halvings,
                         best["result"].stop_reason)
