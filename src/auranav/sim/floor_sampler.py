"""Gray value under a floor sensor's spot: a spot-averaged floor image and bilinear lookup."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame


def disk_kernel(diameter_px: float, *, supersample: int = 8) -> NDArray[np.float32]:
    """Return a normalised kernel of the area each pixel shares with a centred disk.

    Parameters
    ----------
    diameter_px : float
        Disk diameter in pixels (any positive size; below one pixel the kernel is 1x1).
    supersample : int
        Sub-samples per pixel edge used to estimate the covered area.

    Returns
    -------
    (K, K) float32 array
        Weights summing to 1, K odd.
    """
    radius = 0.5 * diameter_px
    half = int(np.ceil(radius - 0.5)) if radius > 0.5 else 0
    size = 2 * half + 1
    offsets = (np.arange(size * supersample) + 0.5) / supersample - 0.5 - half
    xx, yy = np.meshgrid(offsets, offsets)
    inside = (xx * xx + yy * yy <= radius * radius).astype(np.float64)
    cover = inside.reshape(size, supersample, size, supersample).mean(axis=(1, 3))
    if cover.sum() == 0.0:
        cover[half, half] = 1.0
    kernel: NDArray[np.float32] = (cover / cover.sum()).astype(np.float32)
    return kernel


class FloorSampler:
    """Look up the spot-averaged gray value at world points.

    The floor image is blurred once with a disk of the spot diameter (border: edge pixels
    repeated), then sampled bilinearly between pixel centres (``cv2.remap`` with float maps);
    points off the map read the nearest edge pixel.

    Parameters
    ----------
    image : (H, W) uint8 array
        Gray floor, 0 black .. 255 white; at least 2x2.
    frame : GridFrame
        Placement of ``image``.
    spot_diameter_m : float
        Diameter of the averaged spot, in metres.
    """

    def __init__(self, image: NDArray[np.uint8], frame: GridFrame, spot_diameter_m: float) -> None:
        if image.shape[0] < 2 or image.shape[1] < 2:
            raise InputError(f"floor image must be at least 2x2 pixels, got shape {image.shape}")
        kernel = disk_kernel(spot_diameter_m / frame.resolution_m)
        blurred = cv2.filter2D(
            image.astype(np.float32), -1, kernel, borderType=cv2.BORDER_REPLICATE
        )
        self.blurred: NDArray[np.float32] = np.asarray(blurred, dtype=np.float32)
        self._flat = self.blurred.ravel()
        self._height, self._width = image.shape
        self._col0 = frame.origin_m[0] / frame.resolution_m + 0.5
        self._row0 = frame.height - 0.5 + frame.origin_m[1] / frame.resolution_m
        self._inv_res = 1.0 / frame.resolution_m

    def pixel_affine(self) -> tuple[float, float, float]:
        """Return ``(scale, col0, row0)``: ``col = x * scale - col0``, ``row = row0 - y * scale``.

        Returns
        -------
        tuple of float
            Pixels per metre and the offsets of the :class:`GridFrame` conversion.
        """
        return self._inv_res, self._col0, self._row0

    def gray(self, x_m: NDArray[np.float64], y_m: NDArray[np.float64]) -> NDArray[np.float32]:
        """Return the spot-averaged gray value at world points (exact bilinear interpolation).

        Parameters
        ----------
        x_m, y_m : (M, K) float64 arrays
            World coordinates of the points, in metres (any 2-D shape, both equal).

        Returns
        -------
        (M, K) float32 array
            Gray value 0..255 (fractional).
        """
        pixels = np.empty(x_m.shape + (2,), dtype=np.float32)
        pixels[..., 0] = x_m * self._inv_res - self._col0
        pixels[..., 1] = self._row0 - y_m * self._inv_res
        return self.gray_at_pixels(pixels)

    def gray_at_pixels(self, pixels: NDArray[np.float32]) -> NDArray[np.float32]:
        """Return the spot-averaged gray value at fractional pixel positions.

        Parameters
        ----------
        pixels : (..., 2) float32 array
            (col, row) of each point; integers are pixel centres.

        Returns
        -------
        (...) float32 array
            Gray value 0..255 (fractional); off the image the nearest edge pixel.
        """
        # float32 maps: OpenCV interpolates exactly (no fixed-point table); border: edge repeated.
        # One row of points keeps OpenCV from farming tiny work out to its thread pool.
        flat = pixels.reshape(1, -1, 2)
        gray = cv2.remap(
            self.blurred, flat, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
        )
        out: NDArray[np.float32] = np.asarray(gray, dtype=np.float32).reshape(pixels.shape[:-1])
        return out
