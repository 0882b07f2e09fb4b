"""data.features: the log-mel columns of a frame hear what is in the frame's own samples."""

import numpy as np

from drum_learning.data import features as feat


def test_a_tone_peaks_in_its_mel_band() -> None:
    rate, n_mels = 44100, 40
    t = np.arange(rate) / rate
    tone = (0.5 * np.sin(2 * np.pi * 1000.0 * t)).astype(np.float32)
    bounds = np.arange(0, rate + 1, 882)
    db = feat.log_mel_frames(tone, 0, rate, bounds, n_mels, 4, 1024, 30.0, 16000.0)
    assert db.shape == (len(bounds) - 1, n_mels, 4)
    centres = feat.mel_to_hz(np.linspace(feat.hz_to_mel(30.0), feat.hz_to_mel(16000.0), n_mels + 2))[1:-1]
    band = int(np.abs(centres - 1000.0).argmin())
    assert abs(int(np.median(db[5:-5].argmax(axis=1))) - band) <= 1
    silence = feat.log_mel_frames(np.zeros(rate, np.float32), 0, rate, bounds, n_mels, 4, 1024, 30.0, 16000.0)
    assert (silence == feat.LOG_FLOOR_DB).all()


def test_blocks_and_offsets_do_not_change_columns() -> None:
    rng = np.random.default_rng(0)
    audio = rng.standard_normal(20000).astype(np.float32)
    bounds = 5000 + np.cumsum(np.r_[0, rng.integers(300, 900, 15)])
    whole = feat.log_mel_frames(audio, 1000, 16000, bounds, 16, 3, 256, 20.0, 8000.0)
    blocks = feat.log_mel_frames(audio, 1000, 16000, bounds, 16, 3, 256, 20.0, 8000.0, block=4)
    np.testing.assert_array_equal(whole, blocks)
    # the same samples given from another first index give the same columns
    shifted = feat.log_mel_frames(audio[2000:], 3000, 16000, bounds, 16, 3, 256, 20.0, 8000.0)
    np.testing.assert_allclose(shifted, whole, atol=1e-4)


def test_filterbank_has_equal_area_triangles() -> None:
    bank = feat.mel_filterbank(44100, 2048, 32, 30.0, 16000.0)
    df = 44100 / 2048
    assert bank.shape == (32, 1025) and (bank >= 0).all()
    np.testing.assert_allclose(bank.sum(axis=1) * df, 1.0, rtol=0.1)
