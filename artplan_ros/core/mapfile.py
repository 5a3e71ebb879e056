# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
nav2 map files (the map_server format) as work spaces.

A map file is a YAML mapping with ``image`` (a PGM/PNG path relative to the
YAML), ``resolution`` (m/cell), ``origin`` ([x, y, yaw] of the lower-left
corner), ``negate``, ``occupied_thresh``, ``free_thresh`` and ``mode``, read
as nav2's map_server reads it: a pixel's occupancy probability is
(255 - shade) / 255 (shade / 255 when negated), above occupied_thresh it is
occupied, below free_thresh free, in between unknown (``trinary``) or scaled
(``scale``; a transparent pixel is unknown there). ``raw`` is refused: its
values are not probabilities. The image is read with Pillow.

The work space is binary (paper, sec. 3.2): a cell is free only where the map
says free; occupied, scaled and unknown cells are obstacles (a robot does not
plan through space nobody has seen). Row 0 of the grid is the image's top row.
"""

from __future__ import annotations

from dataclasses import dataclass
import io
import math
from pathlib import Path

import numpy as np
import yaml

from .files import load_yaml, read_input_file

#: sides of an accepted map (cells)
MIN_SIDE, MAX_SIDE = 5, 1024
MODES = ('trinary', 'scale')
_LIMIT = 64 * 1024 * 1024     # bytes of an image or YAML file


class MapFileError(ValueError):
    """A malformed map file; the message names the file and the problem."""


@dataclass(frozen=True, eq=False)
class MapData:
    """A loaded map: obstacle grid (True = obstacle, row 0 at the top), metres per cell, origin."""

    path: str
    grid: np.ndarray
    resolution: float
    origin_x: float
    origin_y: float


def _number(doc: dict, key: str, where: str, default=None) -> float:
    value = doc.get(key, default)
    if value is None:
        raise MapFileError(f"{where}: missing '{key}'")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MapFileError(f"{where}: '{key}' must be a finite number, got {value!r}")
    return float(value)


def occupancy_probability(image, negate: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Return (probability per pixel, alpha or None), both in [0, 1], of an image as map_server."""
    mode = image.mode
    alpha = None
    if mode in ('LA', 'RGBA', 'PA'):
        arr = np.asarray(image.convert('RGBA'), dtype=np.float64)
        shade = arr[..., :3].mean(axis=2)
        alpha = arr[..., 3] / 255.0
    elif mode in ('1', 'L', 'P', 'RGB'):
        arr = np.asarray(image.convert('RGB') if mode in ('P', 'RGB') else image.convert('L'),
                         dtype=np.float64)
        shade = arr.mean(axis=2) if arr.ndim == 3 else arr
    elif mode in ('I', 'I;16', 'I;16B', 'I;16L'):
        shade = np.asarray(image, dtype=np.float64) * (255.0 / 65535.0)
    else:
        raise ValueError(f'unsupported image mode {mode!r}')
    p = shade / 255.0 if negate else (255.0 - shade) / 255.0
    return p, alpha


def load_map_file(path: str | Path) -> MapData:
    """Read a nav2 map YAML and its image; MapFileError names the file and the problem."""
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    where = str(path)
    raw = read_input_file(path, 'map file', MapFileError, limit=_LIMIT)
    try:
        doc = load_yaml(raw.decode('utf-8'))
    except UnicodeDecodeError:
        raise MapFileError(f'{where}: not UTF-8 text (a map file is YAML)') from None
    except (yaml.YAMLError, ValueError, TypeError, RecursionError) as exc:
        raise MapFileError(f"{where}: not valid YAML: {' '.join(str(exc).split())}") from None
    if not isinstance(doc, dict):
        raise MapFileError(
            f"{where}: expected a YAML mapping with 'image', 'resolution' and 'origin'")
    image_name = doc.get('image')
    if not isinstance(image_name, str) or not image_name:
        raise MapFileError(f"{where}: missing or non-string 'image'")
    res = _number(doc, 'resolution', where)
    if res <= 0:
        raise MapFileError(f"{where}: 'resolution' must be positive, got {res}")
    origin = doc.get('origin')
    if (not isinstance(origin, list) or len(origin) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in origin)):
        raise MapFileError(
            f"{where}: 'origin' must be a list of three numbers [x, y, yaw], got {origin!r}")
    if origin[2] != 0:
        raise MapFileError(f"{where}: 'origin' yaw {origin[2]} is not supported (only 0: the map "
                           f'axes '
                           "are the frame's axes)")
    negate = doc.get('negate', 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise MapFileError(f"{where}: 'negate' must be 0 or 1, got {negate!r}")
    occ = _number(doc, 'occupied_thresh', where, 0.65)
    free = _number(doc, 'free_thresh', where, 0.25)
    if not 0.0 <= free < occ <= 1.0:
        raise MapFileError(f'{where}: thresholds out of order: need 0 <= free_thresh < '
                           f'occupied_thresh '
                           f'<= 1, got free_thresh {free}, occupied_thresh {occ}')
    mode = doc.get('mode', 'trinary')
    if mode == 'raw':
        raise MapFileError(f"{where}: mode 'raw' is refused: its pixel values are not occupancy "
                           'probabilities, so free and obstacle cells cannot be told (use trinary '
                           'or scale)')
    if mode not in MODES:
        raise MapFileError(f'{where}: unknown mode {mode!r} (trinary or scale)')

    image_path = (
        (path.parent / image_name) if not Path(image_name).is_absolute() else Path(image_name)
    )
    try:
        data = read_input_file(image_path, 'map image', MapFileError, limit=_LIMIT)
    except MapFileError as exc:
        raise MapFileError(f'{where}: image {exc}') from None
    try:
        with Image.open(io.BytesIO(data)) as img:
            if img.format not in ('PPM', 'PNG'):
                raise MapFileError(f'{where}: image {image_path} is {img.format}, not PGM or PNG')
            img.load()
            w, h = img.size
            if not (MIN_SIDE <= w <= MAX_SIDE and MIN_SIDE <= h <= MAX_SIDE):
                raise MapFileError(f'{where}: image {image_path} is {w}x{h} pixels; each side '
                                   f'must be '
                                   f'{MIN_SIDE}..{MAX_SIDE}')
            p, alpha = occupancy_probability(img, bool(negate))
    except MapFileError:
        raise
    except UnidentifiedImageError:
        raise MapFileError(f'{where}: image {image_path} is not a PGM or PNG image') from None
    except (OSError, ValueError, SyntaxError) as exc:
        raise MapFileError(f'{where}: image {image_path} is not a valid PGM or PNG image '
                           f"({' '.join(str(exc).split())})") from None
    free_cells = p < free
    if mode == 'scale' and alpha is not None:
        free_cells &= alpha >= 1.0          # transparent = unknown
    return MapData(path=where, grid=~free_cells, resolution=res,
                   origin_x=float(origin[0]), origin_y=float(origin[1]))


def write_map_file(folder: str | Path, name: str, grid: np.ndarray, resolution: float = 0.05,
                   origin: tuple[float, float] = (0.0, 0.0)) -> Path:
    """
    Write a grid as a map_server map file (<name>.pgm + <name>.yaml); return the YAML.

    Write a grid (True = obstacle, row 0 at the top) as <name>.pgm + <name>.yaml in the
    map_server format (occupied 0, free 254, trinary); load_map_file reads it back.
    """
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    pixels = np.where(np.asarray(grid, dtype=bool), 0, 254).astype(np.uint8)
    Image.fromarray(pixels, mode='L').save(folder / f'{name}.pgm', format='PPM')
    yml = folder / f'{name}.yaml'
    yml.write_text(f'image: {name}.pgm\nresolution: {resolution}\n'
                   f'origin: [{float(origin[0])}, {float(origin[1])}, 0.0]\n'
                   'negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n')
    return yml
