"""Reading path images (a dark line on a light background) and turning them into line masks."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
from PIL import Image as PILImage
from PIL import UnidentifiedImageError

from auranav.errors import InputError
from auranav.types import BoolGrid, Image


def read_path_image(path: str | os.PathLike[str]) -> Image:
    """Read a path image as uint8 gray, RGB or RGBA.

    Parameters
    ----------
    path : str or path-like
        Image file (PNG, JPEG, ... anything Pillow reads).

    Returns
    -------
    (H, W), (H, W, 3) or (H, W, 4) uint8 array
        Gray, RGB or RGBA; palette and 16-bit images are converted.

    Raises
    ------
    InputError
        The file is missing, unreadable or not an image (the message names the file).
    """
    file = Path(path)
    if not file.exists():
        raise InputError(f"path image not found: {file}")
    if not file.is_file():
        raise InputError(f"path image is not a file: {file}")
    try:
        with PILImage.open(file) as img:
            img.load()
            mode = img.mode
            if mode in ("I;16", "I;16B", "I;16L", "I"):
                wide = np.asarray(img, dtype=np.float64)
                top = 65535.0 if wide.max() > 255 else 255.0
                return np.clip(np.rint(wide / top * 255.0), 0, 255).astype(np.uint8)
            if mode not in ("L", "RGB", "RGBA"):
                has_alpha = "A" in mode or "transparency" in img.info
                converted = img.convert("RGBA" if has_alpha else "RGB")
                return np.asarray(converted, dtype=np.uint8).copy()
            return np.asarray(img, dtype=np.uint8).copy()
    except (UnidentifiedImageError, OSError, ValueError) as error:
        raise InputError(f"cannot read {file} as an image: {error}") from error


def line_mask(image: Image, *, threshold: float = 0.5) -> BoolGrid:
    """Return True on the dark line of a path image.

    Parameters
    ----------
    image : (H, W), (H, W, 3) or (H, W, 4) uint8 array
        Gray, RGB or RGBA; alpha is composited on white, so transparent pixels are background.
        Anti-aliased edges are split at ``threshold``.
    threshold : float
        Brightness in (0, 1) below which a pixel is on the line.

    Returns
    -------
    (H, W) bool array
        True on the line.

    Raises
    ------
    InputError
        The array is not an image of a supported shape, or the threshold is out of range.
    """
    if not 0.0 < threshold < 1.0:
        raise InputError(f"threshold must be in (0, 1), got {threshold}")
    a = np.asarray(image)
    if a.dtype != np.uint8:
        raise InputError(f"image must be uint8, got {a.dtype}")
    level = threshold * 255.0
    if a.ndim == 2:
        return np.asarray(a < level)
    if a.ndim == 3 and a.shape[2] == 3:
        return np.asarray(cv2.cvtColor(np.ascontiguousarray(a), cv2.COLOR_RGB2GRAY) < level)
    if a.ndim == 3 and a.shape[2] == 4:
        rgb = a[..., :3].astype(np.float32) / 255.0
        gray = rgb @ np.array([0.299, 0.587, 0.114], dtype=np.float32)
        alpha = a[..., 3].astype(np.float32) / 255.0
        gray = alpha * gray + (1.0 - alpha)
    else:
        raise InputError(f"image must have shape (H, W), (H, W, 3) or (H, W, 4), got {a.shape}")
    return np.asarray(gray < threshold)
