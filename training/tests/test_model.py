"""Autoencoder, loss, data batches and training loop on tiny synthetic two-layer spheres."""
from __future__ import annotations

import dataclasses
import socket

import numpy as np
import pytest
import torch

from training.data.measurements import CIRCUMFERENCES, LENGTHS
from training.model import loss as loss_module
from training.model.hierarchy import Hierarchy, build_hierarchy
from training.model.network import (
    LATENT_LAYOUT,
    ModelConfig,
    TailorMeAutoencoder,
    latent_names,
    parameter_count,
    use_sparse_products,
    uses_sparse_products,
)
from training.model.train import TrainConfig, build_model, inherited_subjects, load_model, train
from training.tests.conftest import deformed

TINY = ModelConfig(channels=(4, 8, 16), skeleton_latents=6, soft_latents=5)
SUBJECTS = 6


class SphereData:
    """A synthetic Cartesian data set: skeleton k scales the sphere, tissue m adds a bulge.

    X_km = [skin: deformed(sphere, scale_k, bulge_m); wrap: 0.6 * sphere * scale_k outside E].
    Measurements: the three scales (lengths) and four functions of the bulge (circumferences).
    """

    def __init__(self, skin: np.ndarray, e_mask: np.ndarray, seed: int = 0):
        rng = np.random.default_rng(seed)
        self.skin, self.outside = skin, np.flatnonzero(~e_mask)
        self.scales = rng.uniform(0.8, 1.2, (SUBJECTS, 3))
        self.bulges = rng.uniform(0.0, 0.4, SUBJECTS)
        xs = np.stack([self.sample(k, m) for k in range(SUBJECTS) for m in range(SUBJECTS)])
        ms = np.stack([self.measure(k, m) for k in range(SUBJECTS) for m in range(SUBJECTS)])
        self.x_mean, self.x_std = xs.mean(0), np.maximum(xs.std(0), 1e-3)
        self.m_mean, self.m_std = ms.mean(0), ms.std(0) + 1e-6

    def sample(self, k: int, m: int) -> np.ndarray:
        skin = deformed(self.skin, tuple(self.scales[k]), self.bulges[m])
        return np.concatenate([skin, 0.6 * self.skin[self.outside] * self.scales[k]])

    def measure(self, k: int, m: int) -> np.ndarray:
        b = self.bulges[m]
        return np.concatenate([self.scales[k], [b, b * b, b * self.scales[k, 0], np.sqrt(b)]])

    def arm_weight(self) -> np.ndarray:
        """(V + W,) a stand-in for the arm's skinning weights: 1 at x > 0.3, 0 at x < 0, a ramp between."""
        rows = np.concatenate([self.skin, self.skin[self.outside]])
        return np.clip(rows[:, 0] / 0.3, 0.0, 1.0)

    def batch(self, split: str, quadruplets: int, rng: np.random.Generator):
        rows = []
        for _ in range(quadruplets):
            k, l = rng.choice(SUBJECTS, 2, replace=False)
            m, n = rng.choice(SUBJECTS, 2, replace=False)
            rows += [(k, m), (k, n), (l, m), (l, n)]
        x = np.stack([self.sample(k, m) for k, m in rows]).astype(np.float32)
        meas = np.stack([(self.measure(k, m) - self.m_mean) / self.m_std for k, m in rows])
        return x, meas.astype(np.float32)


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """Tiny tensors: a second thread only adds wake-up waits (long ones on a busy machine)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def setup(sphere_layers) -> tuple[Hierarchy, SphereData]:
    skin, _, faces, e_mask = sphere_layers
    hierarchy = build_hierarchy(skin, faces, e_mask, levels=TINY.levels, factor=TINY.factor,
                                spiral_length=TINY.spiral_length)
    return hierarchy, SphereData(skin, e_mask)


def _model(setup, seed: int = 0) -> TailorMeAutoencoder:
    torch.manual_seed(seed)
    return build_model(TINY, *setup)


def _tensors(data, quadruplets: int = 3, seed: int = 1):
    x, m = data.batch("train", quadruplets, np.random.default_rng(seed))
    return torch.from_numpy(x), torch.from_numpy(m)


def test_shapes_and_latent_order(setup):
    model = _model(setup)
    x, m = _tensors(setup[1])
    n = x.shape[1]
    assert n == setup[0].skin.vertex_counts[0] + setup[0].wrap.vertex_counts[0]
    z96 = model.encode(x)
    assert z96.shape == (12, TINY.learned_latents)
    x_hat, z = model(x, m)
    assert x_hat.shape == (12, n, 3) and z.shape == (12, TINY.latent_size)
    b, s = TINY.skeleton_latents, TINY.soft_latents
    # [B | lengths | S | circumferences], measurements verbatim.
    torch.testing.assert_close(z[:, :b], z96[:, :b])
    torch.testing.assert_close(z[:, b:b + 3], m[:, :3])
    torch.testing.assert_close(z[:, b + 3:b + 3 + s], z96[:, b:])
    torch.testing.assert_close(z[:, b + 3 + s:], m[:, 3:])
    torch.testing.assert_close(model.decode(z), x_hat)
    names = latent_names(TINY)
    assert names[b:b + 3] == list(LENGTHS) and names[-4:] == list(CIRCUMFERENCES)
    assert len(names) == TINY.latent_size
    layout = dict(LATENT_LAYOUT)
    assert (layout["skeleton"], layout["lengths"]) == (slice(0, 48), slice(48, 51))
    assert (layout["soft"], layout["circumferences"]) == (slice(51, 99), slice(99, 103))
    with pytest.raises(ValueError):
        model.encode(x[:, :-1])


def test_normalization_lives_in_buffers(setup):
    model = _model(setup)
    state = model.state_dict()
    for name in ("x_mean", "x_std", "m_mean", "m_std"):
        assert name in state and name not in dict(model.named_parameters())
    np.testing.assert_allclose(state["x_std"].numpy(), setup[1].x_std, rtol=1e-6)
    # With a zero decoder the output is the mean shape, in meters.
    with torch.no_grad():
        for conv in (model.skin.dec[0], model.wrap.dec[0]):
            conv.layer.weight.zero_()
            conv.layer.bias.zero_()
        out = model.decode(torch.randn(2, TINY.latent_size))
    torch.testing.assert_close(out[0], model.x_mean)


def _quadruplet_latents(q: int, b: int, s: int, seed: int = 0) -> torch.Tensor:
    """(4q, b + s) latents with exactly shared parts: km, kn share B_k; km, lm share S_m. Each
    part's columns have a unit second moment, so the raw C of Eq. 4 has a unit diagonal too."""
    g = torch.Generator().manual_seed(seed)
    unit = lambda t: t / t.pow(2).mean(0, keepdim=True).sqrt()
    bk, bl, sm, sn = (unit(torch.randn(q, d, generator=g)) for d in (b, b, s, s))
    rows = [torch.cat(p, 1) for p in ((bk, sm), (bk, sn), (bl, sm), (bl, sn))]
    return torch.stack(rows, 1).reshape(4 * q, b + s)


def test_barlow_terms():
    config = ModelConfig(skeleton_latents=8, soft_latents=8)
    z = _quadruplet_latents(32, 8, 8)
    x = torch.zeros(128, 5, 3)
    shuffled = z[torch.randperm(128, generator=torch.Generator().manual_seed(1))]
    for correlation in ("raw", "standardized"):
        loss_config = loss_module.LossConfig(barlow_correlation=correlation)
        _, parts = loss_module.quadruplet_loss(x, x, torch.ones(5, 3), z, config, loss_config)
        assert parts["on_diagonal"] < 1e-6 and parts["reconstruction"] == 0.0
        _, mixed = loss_module.quadruplet_loss(x, x, torch.ones(5, 3), shuffled, config, loss_config)
        assert mixed["on_diagonal"] > 1.0
    # Raw (Eq. 4 as printed) sees the latents' scale, standardized does not.
    _, doubled = loss_module.quadruplet_loss(x, x, torch.ones(5, 3), 2 * z, config,
                                             loss_module.LossConfig(barlow_correlation="raw"))
    assert doubled["on_diagonal"] > 1.0
    _, doubled = loss_module.quadruplet_loss(x, x, torch.ones(5, 3), 2 * z, config,
                                             loss_module.LossConfig(barlow_correlation="standardized"))
    assert doubled["on_diagonal"] < 1e-6
    a = torch.randn(50, 4, dtype=torch.float64)
    torch.testing.assert_close(loss_module.cross_correlation(a, a + 1, standardized=False), a.T @ (a + 1) / 50)
    # Standardized: a batch with itself has unit diagonal.
    c = loss_module.cross_correlation(a, a)
    torch.testing.assert_close(torch.diagonal(c), torch.ones(4, dtype=torch.float64), atol=1e-6, rtol=0)
    expected = np.corrcoef(a.numpy().T)
    np.testing.assert_allclose(c.numpy(), expected, atol=1e-6)
    total, on, off = loss_module.barlow_twins(a, a, lam=0.5, standardized=True)
    assert float(on) < 1e-9 and abs(float(total) - 0.5 * float(off)) < 1e-9


def test_z103_and_z96_give_the_same_barlow_loss(setup):
    model = _model(setup)
    x, m = _tensors(setup[1])
    with torch.no_grad():
        x_hat, z = model(x, m)
        _, with_103 = loss_module.quadruplet_loss(x_hat, x, model.x_std, z, TINY)
        _, with_96 = loss_module.quadruplet_loss(x_hat, x, model.x_std, model.encode(x), TINY)
    for key in ("barlow_skeleton", "barlow_soft", "reconstruction"):
        assert with_103[key] == pytest.approx(with_96[key], rel=1e-5)
    # Only the 103-wide code carries the measurements that L_M decorrelates from the latents.
    assert with_96["measurement_decorrelation"] == 0.0 < with_103["measurement_decorrelation"]


def test_measurement_decorrelation_sees_a_copied_measurement():
    b, q = TINY.skeleton_latents, 16
    z = torch.randn(4 * q, TINY.latent_size)
    x = torch.zeros(4 * q, 2, 3)
    _, independent = loss_module.quadruplet_loss(x, x, torch.ones(2, 3), z, TINY)
    z[:, 0] = z[:, b + 1]  # a skeleton latent copies the arm length
    _, copied = loss_module.quadruplet_loss(x, x, torch.ones(2, 3), z, TINY)
    assert copied["measurement_decorrelation"] > independent["measurement_decorrelation"] + 0.9


def test_gradient_flows_everywhere(setup):
    model = _model(setup)
    x, m = _tensors(setup[1])
    x_hat, z = model(x, m)
    total, parts = loss_module.quadruplet_loss(x_hat, x, model.x_std, z, TINY)
    total.backward()
    assert set(parts) >= {"total", "reconstruction", "barlow_skeleton", "barlow_soft", "mae_mm"}
    for name, p in model.named_parameters():
        assert p.grad is not None and torch.isfinite(p.grad).all(), name
        assert p.grad.abs().sum() > 0, name
    assert parameter_count(model) == sum(p.numel() for p in model.parameters())


def test_sparse_products_change_neither_the_loss_nor_its_gradients(setup):
    """use_sparse_products is a speed switch: same loss and gradients, and it switches back."""
    def loss_and_gradients(model):
        x, m = _tensors(setup[1])
        x_hat, z = model(x, m)
        total, _ = loss_module.quadruplet_loss(x_hat, x, model.x_std, z, TINY)
        model.zero_grad()
        total.backward()
        return total.detach(), {n: p.grad.clone() for n, p in model.named_parameters()}

    model = _model(setup)
    with torch.no_grad():
        for p in model.parameters():  # the blendshapes start at zero; give every path a value
            p.add_(0.01 * torch.randn_like(p))
    want, want_grads = loss_and_gradients(model)
    use_sparse_products(model)
    assert uses_sparse_products(model) and model.skin.pools[0].sparse_up is not None
    got, got_grads = loss_and_gradients(model)
    torch.testing.assert_close(got, want, atol=1e-5, rtol=1e-5)
    for name, grad in want_grads.items():
        torch.testing.assert_close(got_grads[name], grad, atol=1e-5, rtol=1e-4, msg=name)
    use_sparse_products(model, False)
    assert model.skin.fused_decoder is None and model.wrap.pools[0].sparse_up is None


def _fixed_loss(model, data) -> float:
    x, m = _tensors(data, quadruplets=4, seed=123)
    with torch.no_grad():
        x_hat, z = model(x, m)
        return loss_module.quadruplet_loss(x_hat, x, model.x_std, z, TINY)[1]["total"]


QUICK = TrainConfig(steps=30, quadruplets=4, lr=2e-3, checkpoint_every=10, epoch_steps=10,
                    validation_quadruplets=4)


def test_training_reduces_the_loss(setup, tmp_path):
    before = _fixed_loss(_model(setup, QUICK.seed), setup[1])
    model = train(setup[1], setup[0], tmp_path, TINY, QUICK, progress=False)
    assert _fixed_loss(model, setup[1]) < 0.8 * before
    assert {p.name for p in tmp_path.iterdir()} >= {"last.pt", "best.pt", "log.jsonl"}
    loaded, ckpt = load_model(tmp_path / "last.pt", hierarchy=setup[0])
    assert ckpt["step"] == QUICK.steps and ckpt["model_config"]["channels"] == TINY.channels
    x, m = _tensors(setup[1])
    with torch.no_grad():
        torch.testing.assert_close(loaded(x, m)[0], model(x, m)[0])


def test_resume_continues_the_step_counter(setup, tmp_path):
    short = dataclasses.replace(QUICK, steps=3, checkpoint_every=100, epoch_steps=100)
    long = dataclasses.replace(short, steps=5)
    train(setup[1], setup[0], tmp_path / "a", TINY, short, progress=False)
    assert torch.load(tmp_path / "a" / "last.pt", weights_only=True)["step"] == 3
    resumed = train(setup[1], setup[0], tmp_path / "a", TINY, long, resume=True, progress=False)
    ckpt = torch.load(tmp_path / "a" / "last.pt", weights_only=True)
    assert ckpt["step"] == 5
    straight = train(setup[1], setup[0], tmp_path / "b", TINY, long, progress=False)
    for a, b in zip(resumed.parameters(), straight.parameters()):
        torch.testing.assert_close(a, b)  # same batches per step, same optimizer state


def test_init_starts_from_another_runs_weights(setup, tmp_path):
    """A fine-tuning run (init=) starts from the given checkpoint's weights, not from the seed's,
    with its own step counter, and records where it started."""
    short = dataclasses.replace(QUICK, steps=3, checkpoint_every=100, epoch_steps=100)
    first = train(setup[1], setup[0], tmp_path / "a", TINY, short, progress=False)
    tuned = train(setup[1], setup[0], tmp_path / "b", TINY, dataclasses.replace(short, steps=0),
                  init=tmp_path / "a" / "last.pt", progress=False)
    for a, b in zip(first.parameters(), tuned.parameters()):
        torch.testing.assert_close(a, b)
    ckpt = torch.load(tmp_path / "b" / "last.pt", weights_only=True)
    assert ckpt["step"] == 0 and ckpt["init"]["step"] == 3 and len(ckpt["init"]["sha256"]) == 64


@pytest.mark.parametrize("level", [1, 2])
def test_measurement_blendshapes_start_at_zero_and_keep_the_wrap_on_the_skeleton(setup, tmp_path, level):
    """A fine-tune that adds the blendshapes (on any hierarchy level) starts from the same
    function; once they are trained, a circumference input moves the skin through them but
    never the wrap."""
    short = dataclasses.replace(QUICK, steps=3, checkpoint_every=100, epoch_steps=100)
    base = train(setup[1], setup[0], tmp_path / "a", TINY, short, progress=False)
    shaped = dataclasses.replace(TINY, measurement_blendshapes=True, blendshape_level=level)
    tuned = train(setup[1], setup[0], tmp_path / "b", shaped, dataclasses.replace(short, steps=0),
                  init=tmp_path / "a" / "last.pt", progress=False)
    x, m = _tensors(setup[1])
    with torch.no_grad():
        torch.testing.assert_close(tuned(x, m)[0], base(x, m)[0])
        tuned.skin_blendshapes.normal_()
        tuned.wrap_blendshapes.normal_()
        z = tuned(x, m)[1]
        moved = z.clone()
        moved[:, -4:] += 1.0  # the circumferences
        split = tuned.split
        before, after = tuned.decode(z), tuned.decode(moved)
    assert (after[:, :split] - before[:, :split]).abs().max() > 0.1
    torch.testing.assert_close(after[:, split:], before[:, split:])
    with pytest.raises(ValueError):  # the other way round is not a fine-tune of the same model
        train(setup[1], setup[0], tmp_path / "c", TINY, dataclasses.replace(short, steps=0),
              init=tmp_path / "b" / "last.pt", progress=False)


def test_a_local_arm_length_moves_only_the_rows_it_weighs(setup, tmp_path):
    """With local_arm_length, the fine-tune that adds the blendshapes still starts from the
    first stage's function except for the arm-length input, which the spiral decoders no
    longer read; that input then moves each row by its arm weight only: rows of weight 0 stay
    where they are to the bit, in both layers."""
    short = dataclasses.replace(QUICK, steps=3, checkpoint_every=100, epoch_steps=100)
    train(setup[1], setup[0], tmp_path / "a", TINY, short, progress=False)
    local = dataclasses.replace(TINY, measurement_blendshapes=True, local_arm_length=True)
    tuned = train(setup[1], setup[0], tmp_path / "b", local, dataclasses.replace(short, steps=0),
                  init=tmp_path / "a" / "last.pt", progress=False)
    weight = setup[1].arm_weight()
    torch.testing.assert_close(tuned.arm_weight, torch.as_tensor(weight, dtype=torch.float32))
    x, m = _tensors(setup[1])
    arm = TINY.skeleton_latents + LENGTHS.index("arm_length")
    with torch.no_grad():
        tuned.skin_blendshapes.normal_()
        tuned.wrap_blendshapes.normal_()
        z = tuned(x, m)[1]
        moved = z.clone()
        moved[:, arm] += 1.0
        motion = (tuned.decode(moved) - tuned.decode(z)).norm(dim=-1)
    assert motion[:, weight == 0].max() == 0
    assert motion[:, weight == 1].min() > 0
    reloaded, _ = load_model(tmp_path / "b" / "last.pt", hierarchy=setup[0])
    torch.testing.assert_close(reloaded.arm_weight, tuned.arm_weight)
    with pytest.raises(ValueError):  # the arm input would act nowhere
        build_model(dataclasses.replace(TINY, local_arm_length=True), *setup)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ddp_worker(rank: int, world: int, port: int, setup, out: str) -> None:
    import os

    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port), RANK=str(rank),
                      WORLD_SIZE=str(world), LOCAL_RANK=str(rank))
    torch.set_num_threads(1)
    config = dataclasses.replace(QUICK, steps=2, epoch_steps=100, checkpoint_every=100)
    model = train(setup[1], setup[0], f"{out}/run", TINY, config, progress=False)
    torch.save(model.state_dict(), f"{out}/rank{rank}.pt")
    torch.distributed.destroy_process_group()


def test_a_fine_tune_inherits_its_checkpoints_subject_count(tmp_path):
    """`train --init` without --subjects continues on the data its weights were trained on."""
    torch.save({"data_config": {"sex": "female", "subjects": 100}}, tmp_path / "weights.pt")
    assert inherited_subjects(tmp_path / "weights.pt") == 100


def test_ddp_ranks_stay_identical(setup, tmp_path):
    torch.multiprocessing.spawn(_ddp_worker, args=(2, _free_port(), setup, str(tmp_path)),
                                nprocs=2, join=True)
    a, b = (torch.load(tmp_path / f"rank{r}.pt", weights_only=True) for r in (0, 1))
    initial = _model(setup, QUICK.seed).state_dict()
    assert not torch.equal(a["to_latent.weight"], initial["to_latent.weight"])
    for name in a:
        torch.testing.assert_close(a[name], b[name], rtol=0, atol=0, msg=name)
    assert torch.load(tmp_path / "run" / "last.pt", weights_only=True)["step"] == 2


def test_pair_table_draws_like_the_sampler(sphere_layers):
    """TrainingData.batch from the pair table equals drawing each sample on the fly."""
    from training.data.dataset import DataConfig, TrainingData
    from training.data.transfer import TransferSystem

    skin, wrap, faces, e_mask = sphere_layers
    skins = np.stack([deformed(skin, (1 + 0.1 * i, 1, 1 - 0.05 * i), 0.1 * i) for i in range(6)])
    wraps = np.stack([deformed(wrap, (1 + 0.1 * i, 1, 1 - 0.05 * i)) for i in range(6)])
    data = TrainingData.__new__(TrainingData)
    data.config = DataConfig(subjects=6)
    data.system = TransferSystem(skins.mean(0), wraps.mean(0), faces, e_mask)
    data.layers = data.system.layers(skins, wraps)
    data.splits = {"train": np.array([0, 2, 3, 5])}
    data.wrap_vertices, data.vertex_count = np.flatnonzero(~e_mask), len(skin)
    data.m_mean, data.m_std, data._tables = np.zeros(7), np.ones(7), {}
    data.measure = lambda x: np.concatenate([x.mean(0), x.std(0), [np.abs(x).max()]])
    x_table, m_table = data.batch("train", 3, np.random.default_rng(5))
    data._tables, data.config = {}, DataConfig(subjects=6, pair_table_bytes=0)
    x_fly, m_fly = data.batch("train", 3, np.random.default_rng(5))
    assert x_table.shape == (12, len(skin) + len(data.wrap_vertices), 3) and m_table.shape == (12, 7)
    np.testing.assert_allclose(x_table, x_fly, atol=1e-6)
    np.testing.assert_allclose(m_table, m_fly, atol=1e-5)


def test_learning_rate_is_constant_then_falls_linearly_to_its_final_fraction():
    from training.model.train import learning_rate

    constant = TrainConfig(steps=100, lr=1e-3)
    assert {learning_rate(constant, s) for s in range(100)} == {1e-3}
    decayed = dataclasses.replace(constant, lr_decay_from_step=60, final_lr_fraction=0.1)
    assert learning_rate(decayed, 59) == 1e-3 and learning_rate(decayed, 60) == 1e-3
    assert abs(learning_rate(decayed, 80) - 0.55e-3) < 1e-12
    assert abs(learning_rate(decayed, 100) - 0.1e-3) < 1e-12


def test_a_fine_tune_decimates_on_its_checkpoints_template(tmp_path):
    """Data rebuilt on another machine can differ in the last bits, and decimation would then
    give another hierarchy: a fine-tune (and its checkpoints) keep the weights' template."""
    from types import SimpleNamespace

    from training.model.train import hierarchy_template

    template = np.random.default_rng(0).normal(size=(10, 3))
    torch.save({"template_skin": torch.from_numpy(template)}, tmp_path / "weights.pt")
    data = SimpleNamespace(template_skin=template + 1e-13)
    np.testing.assert_array_equal(hierarchy_template(data, tmp_path / "weights.pt"), template)
    np.testing.assert_array_equal(hierarchy_template(data, None), template + 1e-13)
    with pytest.raises(ValueError, match="another template"):
        hierarchy_template(SimpleNamespace(template_skin=template + 0.01), tmp_path / "weights.pt")


def test_mixed_codes_lie_between_two_batch_codes_and_carry_no_gradient():
    from training.model.train import mixed_codes

    z = torch.randn(2, 103, requires_grad=True)  # two rows: every mix lies on their segment
    mixed = mixed_codes(z, 50, np.random.default_rng(1))
    assert mixed.shape == (50, 103) and not mixed.requires_grad
    start, step = z.detach()[0], z.detach()[1] - z.detach()[0]
    t = (mixed - start) @ step / (step @ step)
    assert torch.allclose(mixed, start + t[:, None] * step, atol=1e-5)
    assert t.min() >= -1e-6 and t.max() <= 1 + 1e-6 and len(torch.unique(t.round(decimals=4))) > 10
