"""Pixel masks from the colour image behind a small :class:`Segmenter` interface.

:class:`ColourContrastSegmenter` follows the paper's assumption 2 (the cable stands out from
the background by colour): a pixel belongs to the object when it differs clearly from the
background colour (the image's median colour: the table fills most of the view) and matches
the object's reference colour up to shading and highlights (dichromatic reflection: a scaled
reference plus a bounded white specular part, with saturated channels allowed). Morphological refinement closes
seams, fills small holes and drops specks.
:class:`YoloSegmenter` plugs a YOLOv8-seg model in instead (optional extra ``yolo``).
Colours are RGB in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from scipy import ndimage

from nailkit.errors import DesignError, MissingExtraError
from nailkit.tolerances import TOL

@runtime_checkable
class Segmenter(Protocol):
    """Anything that turns an RGB image (H, W, 3) uint8 into a boolean object mask (H, W)."""

    def segment(self, rgb: np.ndarray) -> np.ndarray: ...


def remove_small_components(mask: np.ndarray, min_area_px: int) -> np.ndarray:
    """``mask`` without its 8-connected components smaller than ``min_area_px``."""
    labels, count = ndimage.label(mask, structure=np.ones((3, 3)))
    if count == 0:
        return mask
    areas = np.bincount(labels.ravel())
    keep = areas >= min_area_px
    keep[0] = False
    return keep[labels]


def refine_mask(mask: np.ndarray, closing_px: int, hole_area_px: int, min_area_px: int) -> np.ndarray:
    """Morphological refinement: close gaps up to ``closing_px``, fill holes up to ``hole_area_px``, drop specks.

    Works on the bounding box of the mask (plus a margin), so sparse masks are cheap.
    """
    rows, cols = np.nonzero(mask)
    refined = np.zeros(mask.shape, dtype=bool)
    if len(rows) == 0:
        return refined
    pad = closing_px + 2
    r0, r1 = max(rows.min() - pad, 0), min(rows.max() + pad + 1, mask.shape[0])
    c0, c1 = max(cols.min() - pad, 0), min(cols.max() + pad + 1, mask.shape[1])
    box = np.pad(mask[r0:r1, c0:c1], pad)
    if closing_px > 0:
        box = ndimage.binary_closing(box, iterations=closing_px) | box
    if hole_area_px > 0:
        background, count = ndimage.label(~box)
        areas = np.bincount(background.ravel(), minlength=count + 1)
        hole = areas <= hole_area_px
        hole[0] = False
        hole[np.unique(np.concatenate([background[0], background[-1], background[:, 0], background[:, -1]]))] = False
        box = box | hole[background]
    refined[r0:r1, c0:c1] = remove_small_components(box, min_area_px)[pad:-pad, pad:-pad]
    return refined


@dataclass(frozen=True)
class ColourContrastSegmenter:
    """Colour-contrast segmentation of one object of known colour against the background."""

    reference_rgb: tuple[float, float, float]
    """The object's colour under full light, RGB in [0, 1]."""
    tolerance: float = 0.12
    """Largest colour residual to the shaded reference, fraction of full scale."""
    min_contrast: float = 0.15
    """Smallest colour distance to the background, fraction of full scale."""
    shading: tuple[float, float] = (0.35, 1.6)
    """Allowed brightness scale of the reference (shadowed .. brightly lit)."""
    highlight: float = 0.3
    """Largest white (specular) component added to the reference, fraction of full scale."""
    closing_px: int = 1
    """Morphological closing radius, px."""
    hole_area_px: int = 40
    """Holes up to this area are filled, px."""
    min_area_px: int = 25
    """Components smaller than this are dropped, px."""

    def __post_init__(self):
        ref = np.asarray(self.reference_rgb, dtype=float)
        if ref.shape != (3,) or np.any(ref < 0) or np.any(ref > 1) or not np.any(ref > 0):
            raise DesignError("reference_rgb", self.reference_rgb, "must be three values in [0, 1], not all 0")

    def colour_mask(self, rgb: np.ndarray) -> np.ndarray:
        """Raw per-pixel colour test (before refinement)."""
        rgb = np.asarray(rgb)
        background = np.median(rgb[::8, ::8].reshape(-1, 3), axis=0)
        distance2 = np.zeros(rgb.shape[:2], dtype=np.int32)
        for channel in range(3):
            difference = rgb[..., channel].astype(np.int32) - int(background[channel])
            distance2 += difference * difference
        rows, cols = np.nonzero(distance2 >= (255 * self.min_contrast) ** 2)
        pixels = rgb[rows, cols].astype(np.float32) * np.float32(1 / 255)
        residual = self._dichromatic_residual(pixels)
        mask = np.zeros(distance2.shape, dtype=bool)
        mask[rows, cols] = np.einsum("ij,ij->i", residual, residual) <= self.tolerance**2
        return mask

    def _dichromatic_residual(self, pixels: np.ndarray) -> np.ndarray:
        """Residual (N, 3) of pixels to ``s * reference + w * white`` (body colour plus highlight).

        s is limited to :attr:`shading`, w to [0, :attr:`highlight`]; a channel saturated at
        full scale only counts when the model is darker than it.
        """
        ref = np.asarray(self.reference_rgb, dtype=np.float32)
        rr, r1 = float(ref @ ref), float(ref.sum())
        pr, p1 = pixels @ ref, pixels.sum(axis=1)
        det = rr * 3.0 - r1 * r1
        if det > TOL.weight:
            w = np.clip((rr * p1 - r1 * pr) / det, 0.0, self.highlight)
        else:  # a grey reference: highlights are indistinguishable from shading
            w = np.zeros(len(pixels), dtype=np.float32)
        s = np.clip((pr - w * r1) / rr, *self.shading)
        model = s[:, None] * ref + w[:, None]
        residual = pixels - model
        residual[(pixels >= 254 / 255) & (model > pixels)] = 0.0
        return residual

    def segment(self, rgb: np.ndarray) -> np.ndarray:
        rgb = np.asarray(rgb)
        if rgb.ndim != 3 or rgb.shape[2] != 3:
            raise DesignError("rgb", rgb.shape, "must be an (H, W, 3) image")
        return refine_mask(self.colour_mask(rgb), self.closing_px, self.hole_area_px, self.min_area_px)


class YoloSegmenter:
    """Cable masks from a YOLOv8-seg instance-segmentation model (needs ``nailkit[yolo]``).

    ``weights`` is a path to a trained ``*-seg.pt`` model (nailkit ships none); all instances of
    ``class_ids`` (default: every class) above ``confidence`` are merged into one mask.
    """

    def __init__(self, weights: str, class_ids: tuple[int, ...] | None = None, confidence: float = 0.25):
        try:
            from ultralytics import YOLO
        except ImportError:
            raise MissingExtraError("YOLOv8-seg cable segmentation", "ultralytics", "yolo") from None
        self._model = YOLO(weights)
        self.class_ids = class_ids
        self.confidence = confidence

    def segment(self, rgb: np.ndarray) -> np.ndarray:
        height, width = rgb.shape[:2]
        # ultralytics takes numpy images as BGR
        result = self._model.predict(np.ascontiguousarray(rgb[..., ::-1]), conf=self.confidence, verbose=False,
                                     retina_masks=True)[0]
        mask = np.zeros((height, width), dtype=bool)
        if result.masks is None:
            return mask
        classes = result.boxes.cls.cpu().numpy().astype(int)
        for instance, cls in zip(result.masks.data.cpu().numpy(), classes):
            if self.class_ids is None or cls in self.class_ids:
                mask |= instance[:height, :width] > 0.5
        return mask
