"""Haar-wavelet step approximation of a speed curve (paper section 3.1).

The paper denoises the speed and approximates it by a piecewise-constant (step)
function with a Haar wavelet transform, without saying to which level or how the
details are treated. Our reading: decompose to level ``L`` with PyWavelets, drop every
detail coefficient, reconstruct. The result is the mean of the speed over consecutive
blocks of ``2**L`` frames, the coarsest Haar approximation at that scale. ``L`` is
chosen from a block length in seconds, so the same blocks of time are used at any frame
rate (at 30 fps the default 0.133 s block is 4 frames, at 120 fps 16 frames).
"""

from __future__ import annotations

import math

import numpy as np
import pywt


def level_for(block_s: float, fps: float) -> int:
    """Haar level whose blocks (``2**level`` frames) are closest to ``block_s`` seconds."""
    frames = max(block_s * fps, 1.0)
    return max(0, int(round(math.log2(frames))))


def haar_step(signal: np.ndarray, level: int) -> np.ndarray:
    """``(n,)`` → ``(n,)`` step approximation: Haar approximation at ``level``, details dropped.

    The signal is padded at its end with its last value to a multiple of ``2**level`` so
    every block is whole; the padding is cut off again.

    >>> np.round(haar_step(np.array([1.0, 3.0, 5.0, 7.0]), 1), 9).tolist()
    [2.0, 2.0, 6.0, 6.0]
    """
    x = np.asarray(signal, dtype=np.float64)
    n = x.shape[0]
    if level <= 0 or n == 0:
        return x.copy()
    block = 2**level
    padded_len = -(-n // block) * block
    padded = np.concatenate([x, np.full(padded_len - n, x[-1])]) if padded_len > n else x
    coeffs = pywt.wavedec(padded, "haar", mode="periodization", level=level)
    coeffs = [coeffs[0]] + [np.zeros_like(c) for c in coeffs[1:]]
    return np.asarray(pywt.waverec(coeffs, "haar", mode="periodization")[:n])


def haar_shrink(signal: np.ndarray, level: int | None = None, scale: float = 1.0) -> np.ndarray:
    """Haar denoising as compression (Stollnitz, DeRose & Salesin, the paper's ref. 6):
    decompose fully, keep only the detail coefficients larger than the universal
    threshold ``scale * sigma * sqrt(2 ln n)`` (``sigma`` from the median absolute finest
    detail), reconstruct. Still a step function, but its steps adapt to the signal:
    long where the speed is flat, short at sharp changes.
    """
    x = np.asarray(signal, dtype=np.float64)
    n = x.shape[0]
    if n < 4:
        return x.copy()
    max_level = int(np.floor(np.log2(n)))
    lev = max_level if level is None else min(level, max_level)
    block = 2**lev
    padded_len = -(-n // block) * block
    padded = np.concatenate([x, np.full(padded_len - n, x[-1])]) if padded_len > n else x
    coeffs = pywt.wavedec(padded, "haar", mode="periodization", level=lev)
    thr = scale * _universal(coeffs[-1], padded_len)
    kept = [coeffs[0]] + [pywt.threshold(c, thr, mode="hard") for c in coeffs[1:]]
    return np.asarray(pywt.waverec(kept, "haar", mode="periodization")[:n])


def _universal(finest_detail: np.ndarray, n: int) -> float:
    """Donoho & Johnstone's universal threshold from the finest Haar details."""
    sigma = float(np.median(np.abs(finest_detail))) / 0.6745
    return sigma * float(np.sqrt(2.0 * np.log(max(n, 2))))


def noise_threshold(signal: np.ndarray) -> float:
    """The universal threshold ``sigma * sqrt(2 ln n)`` of ``(n,)``: the largest change
    its noise alone is likely to make (``sigma`` from the finest Haar details, the same
    estimate :func:`haar_shrink` uses).

    >>> noise_threshold(np.zeros(8))
    0.0
    """
    x = np.asarray(signal, dtype=np.float64)
    n = x.shape[0] - x.shape[0] % 2
    if n < 2:
        return 0.0
    detail = pywt.dwt(x[:n], "haar", mode="periodization")[1]
    return _universal(detail, n)
