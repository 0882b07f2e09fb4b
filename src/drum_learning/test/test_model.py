"""nets.autoencoder: shapes for every input subset, the contractive penalty and its gradient, modality dropout, the
loss."""

import itertools

import pytest
import torch

from conftest import TINY
from drum_learning.config import FeatureConfig, ModelConfig
from drum_learning.nets.autoencoder import (
    ContractiveLSTMAutoencoder,
    ModalityDropout,
    ModalityShapes,
    MultimodalAutoencoder,
    contractive_penalty,
    reconstruction_losses,
    total_loss,
)

MODEL_FIELDS = {k: v for k, v in TINY.items() if k in ModelConfig.__dataclass_fields__}
SHAPES = ModalityShapes.from_features(FeatureConfig(image_size=16, n_mels=16, columns_per_frame=2))


def tiny_model(**kw) -> MultimodalAutoencoder:
    torch.manual_seed(0)
    return MultimodalAutoencoder(ModelConfig(**{**MODEL_FIELDS, **kw}), SHAPES)


def inputs(modalities, b=2, t=5):
    return {m: torch.randn(b, t, *SHAPES.frame_shape(m)) for m in modalities}


@pytest.mark.parametrize("tactile, bidirectional", [(False, False), (False, True), (True, False), (True, True)])
def test_every_subset_reconstructs_every_modality(tactile: bool, bidirectional: bool) -> None:
    model = tiny_model(tactile=tactile, bidirectional=bidirectional).eval()
    full = inputs(model.modalities)
    assert model.modalities == ("image", "audio", "joints") + (("tactile",) if tactile else ())
    for r in range(1, len(model.modalities) + 1):
        for subset in itertools.combinations(model.modalities, r):
            out = model({m: full[m] for m in subset})
            assert out.present.tolist() == [[m in subset for m in model.modalities]] * 2
            assert {m: tuple(y.shape) for m, y in out.reconstructions.items()} == {
                m: (2, 5) + SHAPES.frame_shape(m) for m in model.modalities
            }
            assert out.features.shape == (2, 5, model.feature_dim)
            assert out.latent.shape == (2, 5, 12 * (2 if bidirectional else 1))
            assert out.code.shape == (2, 5, 16) and out.contractive.dim() == 0


@pytest.mark.parametrize("site", ["input", "features"])
def test_an_absent_modality_is_a_zeroed_one(site: str) -> None:
    model = tiny_model(dropout_site=site).eval()
    x = inputs(model.modalities)
    audio_only = model({"audio": x["audio"]})
    zeroed = model(x, present=torch.tensor([[False, True, False]] * 2))
    torch.testing.assert_close(audio_only.reconstructions["joints"], zeroed.reconstructions["joints"])
    if site == "features":
        assert (zeroed.features[..., model.slices["image"]] == 0).all()
    assert (zeroed.features[..., model.slices["joints"]] == 0).all()


def test_contractive_penalty_is_the_jacobian_norm() -> None:
    torch.manual_seed(1)
    fusion = ContractiveLSTMAutoencoder(dim=5, hidden=4, lstm_hidden=3).double()
    x = torch.randn(2, 3, 5, dtype=torch.double)
    _, code, _, penalty = fusion(x)

    def layer(v):
        return torch.sigmoid(fusion.encoder(v))

    jac = [torch.autograd.functional.jacobian(layer, x[b, t]) for b in range(2) for t in range(3)]
    assert jac[0].shape == (4, 5)
    torch.testing.assert_close(penalty, torch.stack([(j**2).sum() for j in jac]).mean())


def test_contractive_penalty_gradient() -> None:
    """The closed form's gradient w.r.t. W and b equals that of ||J||_F^2 built by autograd, and finite differences."""
    torch.manual_seed(2)
    w = torch.randn(4, 5, dtype=torch.double, requires_grad=True)
    b = torch.randn(4, dtype=torch.double, requires_grad=True)
    x = torch.randn(3, 5, dtype=torch.double)

    def closed_form(w, b):
        return contractive_penalty(torch.sigmoid(x @ w.T + b), w)

    def by_autograd(w, b):
        norms = []
        for v in x:
            j = torch.autograd.functional.jacobian(lambda u: torch.sigmoid(u @ w.T + b), v, create_graph=True)
            norms.append((j**2).sum())
        return torch.stack(norms).mean()

    g_closed = torch.autograd.grad(closed_form(w, b), (w, b))
    g_auto = torch.autograd.grad(by_autograd(w, b), (w, b))
    for a, c in zip(g_closed, g_auto):
        torch.testing.assert_close(a, c)
    assert torch.autograd.gradcheck(closed_form, (w, b))


def test_modality_dropout_draws_proper_subsets() -> None:
    drop = ModalityDropout(3, p=1.0).train()
    present = drop(4000, generator=torch.Generator().manual_seed(0))
    counts = present.sum(dim=1)
    assert counts.min() >= 1 and counts.max() <= 2  # never none, never all when every sequence is dropped
    subsets = {tuple(row) for row in present.tolist()}
    assert len(subsets) == 6  # every non-empty proper subset of 3 modalities
    half = ModalityDropout(3, p=0.5).train()(4000, generator=torch.Generator().manual_seed(0))
    assert 0.4 < half.all(dim=1).float().mean() < 0.6
    assert ModalityDropout(3, p=1.0).eval()(5).all()  # evaluation sees everything it is given


def test_training_forward_drops_and_loss_is_mean_of_mses() -> None:
    model = tiny_model().train()
    model.modality_dropout.p = 1.0
    x = inputs(model.modalities, b=8)
    out = model(x)
    assert not out.present.all(dim=1).any()
    losses = reconstruction_losses(out, x)
    assert set(losses) == {"image", "audio", "joints"}
    loss = total_loss(losses, out.contractive, 0.5)
    torch.testing.assert_close(loss, (losses["image"] + losses["audio"] + losses["joints"]) / 3 + 0.5 * out.contractive)
    loss.backward()
    assert all(p.grad is not None for p in model.parameters())  # every parameter is used (DDP needs it)
