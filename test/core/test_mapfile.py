# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""nav2 map files (PGM/PNG + YAML) as work spaces, the robot frame, and malformed map files."""

from __future__ import annotations

from artplan_ros.core import mapframe
from artplan_ros.core.engine import run_episode
from artplan_ros.core.experience import Experience
from artplan_ros.core.mapfile import load_map_file, MapFileError
from artplan_ros.core.planner import Planner
from artplan_ros.core.scenarios import load_scenarios, ScenarioError
from artplan_ros.core.vision import VisionSensor
import numpy as np
from PIL import Image
import pytest


def write_map(folder, grid, *, name='m', resolution=0.05, origin=(-1.5, 2.0, 0.0), fmt='PGM',
              extra: str = '', image_name=None, unknown=None):
    """
    Write a grid as a nav2 map.

    Write grid (True = obstacle, row 0 top) as a nav2 map: black 0 occupied, white 254 free,
    205 unknown where `unknown` is True.
    """
    pixels = np.where(np.asarray(grid, bool), 0, 254).astype(np.uint8)
    if unknown is not None:
        pixels[np.asarray(unknown, bool)] = 205
    image_name = image_name or f"{name}.{'pgm' if fmt == 'PGM' else 'png'}"
    Image.fromarray(pixels, mode='L').save(
        folder / image_name, format='PPM' if fmt == 'PGM' else fmt)
    yml = folder / f'{name}.yaml'
    yml.write_text(f'image: {image_name}\nresolution: {resolution}\norigin: [{origin[0]}, '
                   f'{origin[1]}, '
                   f'{origin[2]}]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}')
    return yml


def _grid(rows=12, cols=9, seed=3):
    rng = np.random.default_rng(seed)
    g = rng.random((rows, cols)) < 0.2
    g[0, 0] = g[rows - 1, cols - 1] = False
    return g


@pytest.mark.parametrize('fmt', ['PGM', 'PNG'])
def test_map_file_loads_cells_resolution_origin(tmp_path, fmt):
    g = _grid()
    unknown = np.zeros_like(g)
    unknown[5, 4] = True
    g[5, 4] = False
    yml = write_map(tmp_path, g, fmt=fmt, unknown=unknown)
    mp = load_map_file(yml)
    want = g.copy()
    want[5, 4] = True           # unknown counts as obstacle
    assert mp.grid.shape == (12, 9)
    assert np.array_equal(mp.grid, want)
    assert (mp.resolution, mp.origin_x, mp.origin_y) == (0.05, -1.5, 2.0)


def test_negate_and_scale(tmp_path):
    g = _grid()
    pixels = np.where(g, 0, 254).astype(np.uint8)
    Image.fromarray(255 - pixels, mode='L').save(tmp_path / 'n.pgm')
    (tmp_path / 'n.yaml').write_text('image: n.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: '
                                     '1\n'
                                     'occupied_thresh: 0.65\nfree_thresh: 0.2\nmode: scale\n')
    assert np.array_equal(load_map_file(tmp_path / 'n.yaml').grid, g)


_GOOD = ('image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
         'free_thresh: 0.2\n')


@pytest.mark.parametrize('yaml_text, image, words', [
    (_GOOD.replace('m.pgm', 'gone.pgm'), 'pgm', ['gone.pgm', 'no such map image']),
    (_GOOD.replace('free_thresh: 0.2', 'free_thresh: 0.7'), 'pgm', ['thresholds out of order']),
    (_GOOD, 'text', ['not a valid PGM or PNG image']),
    (_GOOD, 'garbage', ['is not a PGM or PNG image']),
    (_GOOD, 'jpeg', ['JPEG, not PGM or PNG']),
    (_GOOD + 'mode: raw\n', 'pgm', ["mode 'raw' is refused"]),
    (_GOOD + 'mode: fancy\n', 'pgm', ['unknown mode']),
    (_GOOD.replace('resolution: 0.1', 'resolution: -1'), 'pgm', ["'resolution' must be positive"]),
    (_GOOD.replace('resolution: 0.1\n', ''), 'pgm', ["missing 'resolution'"]),
    (_GOOD.replace('[0, 0, 0]', '[0, 0]'), 'pgm', ["'origin' must be a list of three numbers"]),
    (_GOOD.replace('[0, 0, 0]', '[0, 0, 0.5]'), 'pgm', ['yaw 0.5 is not supported']),
    (_GOOD.replace('negate: 0', 'negate: 2'), 'pgm', ["'negate' must be 0 or 1"]),
    ('image: [1]\n', 'pgm', ["'image'"]),
    ('- a\n', 'pgm', ['expected a YAML mapping']),
    (_GOOD, 'tiny', ['3x3 pixels', '5..1024']),
])
def test_malformed_map_files(tmp_path, yaml_text, image, words):
    (tmp_path / 'm.yaml').write_text(yaml_text)
    if image == 'pgm':
        Image.fromarray(np.full((8, 8), 254, np.uint8)).save(tmp_path / 'm.pgm', format='PPM')
    elif image == 'tiny':
        Image.fromarray(np.full((3, 3), 254, np.uint8)).save(tmp_path / 'm.pgm', format='PPM')
    elif image == 'jpeg':
        Image.fromarray(np.full((8, 8), 254, np.uint8)).save(tmp_path / 'm.pgm', format='JPEG')
    elif image == 'garbage':
        (tmp_path / 'm.pgm').write_bytes(b'hello, no image here\x00\x01')
    else:
        (tmp_path / 'm.pgm').write_bytes(b'P5 not really an image\x00\x01')
    with pytest.raises(MapFileError) as err:
        load_map_file(tmp_path / 'm.yaml')
    msg = str(err.value)
    assert '\n' not in msg and str(tmp_path / 'm.yaml') in msg
    for w in words:
        assert w in msg


def test_robot_frame_cells_match_rot90():
    m = np.arange(6 * 4).reshape(6, 4)
    for h in range(4):
        r = mapframe.to_robot_grid(m, h)
        assert np.array_equal(mapframe.to_map_grid(r, h), m)
        for cell in [(0, 0), (5, 3), (2, 1), (4, 0)]:
            rc = mapframe.to_robot_cell(cell, m.shape, h)
            assert r[rc] == m[cell]
            assert mapframe.to_map_cell(rc, m.shape, h) == cell
    # forward (row - 1) in the robot frame is the heading in the map
    frame = mapframe.MapFrame(1.0, 0.0, 0.0, m.shape, mapframe.EAST)
    a, b = frame.map_cell((3, 2)), frame.map_cell((2, 2))
    assert (b[0] - a[0], b[1] - a[1]) == (0, 1)
    assert mapframe.heading_towards((5, 5), (5, 9)) == mapframe.EAST
    assert mapframe.heading_towards((5, 5), (9, 6)) == mapframe.SOUTH
    assert mapframe.heading_towards((5, 5), (4, 1)) == mapframe.WEST
    assert mapframe.heading_towards((5, 5), (1, 5)) == mapframe.NORTH


def _scenario_file(tmp_path, body):
    f = tmp_path / 'sc.yaml'
    f.write_text('scenarios:\n' + body)
    return f


def test_map_file_scenario_heading_and_metres(tmp_path):
    g = np.zeros((10, 30), bool)
    g[2:8, 15] = True                       # a wall between start (west) and goal (east)
    (tmp_path / 'maps').mkdir()
    write_map(tmp_path / 'maps', g, resolution=0.5, origin=(10.0, -2.0, 0.0))
    f = _scenario_file(tmp_path, '- name: east\n  map_file: maps/m.yaml\n  start: [11.25, 0.25]\n'
                       '  goal: [24.25, 0.25]\n')
    (s,) = load_scenarios(f)
    assert s.frame.heading == mapframe.EAST and s.grid.shape == (30, 10)
    # metres round-trip: the start and goal cells' centres
    assert s.frame.metres(s.start) == (11.25, 0.25)
    assert s.frame.metres(s.goal) == (24.25, 0.25)
    assert s.start[0] > s.goal[0]           # the goal is in front (row - 1) in the robot frame
    res = run_episode(s, Planner(seed=1), Experience(), VisionSensor(), index=0)
    assert res.reached_goal and res.shortest_path == 32


@pytest.mark.parametrize('entry, words', [
    ('map_file: maps/m.yaml\n  start: [0.25, 0.25]\n  goal: [99, 0.25]\n',
     ['goal (99, 0.25) m is off the map']),
    ('map_file: maps/m.yaml\n  start: [7.75, 2.25]\n  goal: [0.25, 0.25]\n',
     ['start (7.75, 2.25) m lies in an obstacle']),
    ('map_file: maps/m.yaml\n  goal: [0.25, 0.25]\n', ["needs 'start: [x, y]'"]),
    ('map_file: maps/none.yaml\n  start: [0.25, 0.25]\n  goal: [1, 1]\n',
     ['none.yaml: no such map file']),
    ('map_file: maps/m.yaml\n  start: [a, 1]\n  goal: [1, 1]\n',
     ["'start' must be [x, y] in metres"]),
    ('map_file: maps/m.yaml\n  map: |\n    S...G\n  start: [1, 1]\n  goal: [2, 2]\n', [
     'not both']),
])
def test_bad_map_file_scenarios(tmp_path, entry, words):
    g = np.zeros((10, 30), bool)
    g[2:8, 15] = True
    (tmp_path / 'maps').mkdir()
    write_map(tmp_path / 'maps', g, resolution=0.5, origin=(0.0, 0.0, 0.0))
    f = _scenario_file(tmp_path, f'- name: bad\n  {entry}')
    with pytest.raises(ScenarioError) as err:
        load_scenarios(f)
    msg = str(err.value)
    assert str(f) in msg and "'bad'" in msg and '\n' not in msg
    for w in words:
        assert w in msg


def test_write_map_file_round_trip(tmp_path):
    from artplan_ros.core.generator import walls_map
    from artplan_ros.core.mapfile import write_map_file

    g = walls_map(96, seed=2)
    assert g.any() and not g.all()
    mp = load_map_file(write_map_file(tmp_path / 'out', 'w', g, 0.1, (1.0, -2.0)))
    assert np.array_equal(mp.grid, g) and (
        mp.resolution, mp.origin_x, mp.origin_y) == (0.1, 1.0, -2.0)


def test_plan_learned_facing_north_is_reused_facing_east(tmp_path):
    """
    Check that a plan learned facing north is reused facing east.

    The same structure on two maps, the second turned a quarter clockwise: the robot faces
    north on the first and east on the second, sees the same structure view and follows the plan.
    """
    from artplan_ros.core.engine import run_scenarios
    from artplan_ros.core.mapfile import write_map_file

    a = np.zeros((20, 20), bool)
    a[8, 5:15] = True                                 # a wall between start and goal
    start, goal = (17, 10), (2, 10)                   # goal straight ahead (north)
    b = np.rot90(a, -1)                               # the map turned clockwise: north -> east
    res = 0.5

    def xy(cell, rows):
        return [(cell[1] + 0.5) * res, (rows - 1 - cell[0] + 0.5) * res]
    sb, gb = (mapframe.to_map_cell(c, b.shape, mapframe.EAST) for c in (start, goal))
    write_map_file(tmp_path, 'a', a, res)
    write_map_file(tmp_path, 'b', b, res)
    f = _scenario_file(tmp_path, f'- name: north\n  map_file: a.yaml\n  start: {xy(start, 20)}\n'
                       f'  goal: {xy(goal, 20)}\n- name: east\n  map_file: b.yaml\n  start: '
                       f'{xy(sb, 20)}\n'
                       f'  goal: {xy(gb, 20)}\n')
    north, east = load_scenarios(f)
    assert (north.frame.heading, east.frame.heading) == (mapframe.NORTH, mapframe.EAST)
    assert np.array_equal(north.grid, east.grid) and north.start == east.start
    r1, r2 = run_scenarios([north, east], Planner(seed=2), Experience(), VisionSensor())
    assert r1.reached_goal and r1.new_class
    assert r2.class_id == r1.class_id and not r2.new_class and r2.used_plan and r2.reached_goal
