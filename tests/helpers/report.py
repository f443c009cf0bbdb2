"""Reading what a report wrote: the text of its PDF pages, and whether a figure is blank."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pytest

#: A figure that is not blank: grey-level standard deviation and distinct colours (axes, text,
#: grid and at least two line colours). A white page has std 0 and one colour.
MIN_STD = 0.02
MIN_COLOURS = 8


def assert_not_blank(path):
    img = mpimg.imread(path)[..., :3]
    grey = img.mean(axis=2)
    rgb = (img * 255).astype(np.uint32)
    colours = np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2])
    assert grey.std() > MIN_STD, f"{path}: nearly uniform (std {grey.std():.4f})"
    assert len(colours) >= MIN_COLOURS, f"{path}: only {len(colours)} colours"
    # ink on both halves of the picture (nothing collapsed into one corner)
    h, w = grey.shape
    for part in (grey[:, : w // 2], grey[:, w // 2 :], grey[: h // 2], grey[h // 2 :]):
        assert (part < 0.9).mean() > 0.002


def _pages_text(path):
    pypdf = pytest.importorskip("pypdf")

    return [p.extract_text() for p in pypdf.PdfReader(path).pages]
