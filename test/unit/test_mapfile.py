# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Tests of the nav2 map file reader and writer (aeq_ros.core.maps.mapfile), without ROS.

Expected cell values are worked out here from the raw image bytes and nav2 map_server's rules,
not with the module's own code.
"""

import io
import os
import pickle
import tempfile

from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.mapfile import (IMAGE, load_map_yaml, MapData, MapFileError, METADATA,
                                       MISSING)
from conftest import examples, needs_shared_maps, SHARED_MAPS, TEST_DATA
from hypothesis import event, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
from PIL import Image
import pytest
import yaml

# Hand-written maps of test/data (see its README.md), always there.
WARD = os.path.join(TEST_DATA, 'ward.yaml')
WARD_LENIENT = os.path.join(TEST_DATA, 'ward_lenient.yaml')
SHADES = os.path.join(TEST_DATA, 'shades.yaml')
MISSING_IMAGE = os.path.join(TEST_DATA, 'missing_image.yaml')
# The real nav2 maps beside the repository; the tests that read them skip when they are absent.
TB3 = os.path.join(SHARED_MAPS, 'tb3_sandbox.yaml')
DEPOT = os.path.join(SHARED_MAPS, 'depot.yaml')
EMPTY_ROOM = os.path.join(SHARED_MAPS, 'empty_room.yaml')


def read_pgm(path):
    """Parse a binary (P5) 8-bit PGM by hand: return (width, height, rows of bytes)."""
    with open(path, 'rb') as stream:
        data = stream.read()
    fields = []
    pos = 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            pos = data.index(b'\n', pos) + 1
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        fields.append(data[start:pos])
    pos += 1  # the single whitespace byte after maxval
    assert fields[0] == b'P5'
    width, height, maxval = (int(field) for field in fields[1:])
    assert maxval == 255
    pixels = data[pos:pos + width * height]
    assert len(pixels) == width * height
    rows = [pixels[r * width:(r + 1) * width] for r in range(height)]
    return width, height, rows


def expected_trinary(byte, occupied_thresh, free_thresh, negate=False):
    """Cell value of an 8-bit gray level by map_server's trinary rule."""
    shade = byte / 255.0
    occ = shade if negate else 1.0 - shade
    if occ > occupied_thresh:
        return 100
    if occ < free_thresh:
        return 0
    return -1


def write_yaml(path, **keys):
    """Write a map YAML file with map_server's keys, overridden or removed (None) by ``keys``."""
    doc = {'image': 'img.png', 'resolution': 0.05, 'origin': [0.0, 0.0, 0.0], 'negate': 0,
           'occupied_thresh': 0.65, 'free_thresh': 0.25}
    for key, value in keys.items():
        if value is None:
            doc.pop(key, None)
        else:
            doc[key] = value
    with open(path, 'w') as stream:
        yaml.safe_dump(doc, stream, default_flow_style=None)
    return str(path)


# --- the hand-written maps of test/data ------------------------------------------------------

def image_of(yaml_path):
    """Return the path of the image a map YAML file names (relative to the YAML file)."""
    with open(yaml_path) as stream:
        meta = yaml.safe_load(stream)
    return meta, os.path.join(os.path.dirname(yaml_path), meta['image'])


def test_ward_metadata():
    m = load_map_yaml(WARD)
    assert isinstance(m, MapData)
    assert m.values.dtype == np.int8
    assert m.values.shape == (5, 7)
    assert (m.width, m.height) == (7, 5)
    assert m.resolution == 0.5
    assert m.origin == (-1.0, -0.5, 0.0)
    assert m.source == WARD
    lenient = load_map_yaml(WARD_LENIENT)
    assert (lenient.resolution, lenient.origin) == (0.25, (2.0, 1.0, 0.0))


def test_ward_cells_by_hand():
    # test/data/README.md shows ward.pgm top row first; the grid's row 0 is its bottom row.
    unknown_kept = [[0, 0, 0, 0, 0, 100, -1],
                    [-1, 100, 100, 100, 0, 100, 0],
                    [0, 100, 0, 0, 0, 0, 0],
                    [0, 100, 0, 100, 0, -1, -1],
                    [0, 0, 0, 100, 0, 0, -1]]
    assert load_map_yaml(WARD).values.tolist() == unknown_kept
    # free_thresh 0.25: 205 (occ 0.196) is free; 128 (occ 0.498) stays unknown.
    lenient = [[0, 0, 0, 0, 0, 100, -1],
               [0, 100, 100, 100, 0, 100, 0],
               [0, 100, 0, 0, 0, 0, 0],
               [0, 100, 0, 100, 0, 0, 0],
               [0, 0, 0, 100, 0, 0, 0]]
    assert load_map_yaml(WARD_LENIENT).values.tolist() == lenient


def test_scale_png_by_hand():
    # test/data/shades.png in scale mode (thresholds 0.65 and 0.25): white 0, black 100,
    # 128 -> rint(62.01) = 62, red (occ 0.667) 100, 180 -> 11, 200 (occ 0.216) 0, 100 -> 89,
    # any alpha below 255 -> -1.
    top_to_bottom = [[0, 100, 62, 100], [11, 0, -1, 89], [0, 0, 100, -1]]
    assert load_map_yaml(SHADES).values.tolist() == top_to_bottom[::-1]


def test_values_are_read_only():
    m = load_map_yaml(WARD)
    with pytest.raises(ValueError):
        m.values[0, 0] = 0


def test_missing_image_is_named():
    with pytest.raises(MapFileError) as info:
        load_map_yaml(MISSING_IMAGE)
    message = str(info.value)
    assert 'cannot be read as an image: there is no readable regular file there' in message
    assert os.path.join(TEST_DATA, 'absent.pgm') in message
    assert 'missing_image.yaml' in message
    assert isinstance(info.value, ValueError)


# --- the real maps (../shared/maps), and the hand-written ones by the same rules ---------------

@needs_shared_maps
def test_tb3_sandbox_metadata():
    m = load_map_yaml(TB3)
    assert isinstance(m, MapData)
    assert m.values.dtype == np.int8
    assert m.values.shape == (384, 384)
    assert (m.width, m.height) == (384, 384)
    assert m.resolution == pytest.approx(0.05)
    assert m.origin == pytest.approx((-10.0, -10.0, 0.0))
    assert len(m.origin) == 3
    assert m.source == TB3


@needs_shared_maps
def test_depot_metadata():
    m = load_map_yaml(DEPOT)
    assert m.values.shape == (307, 604)
    assert (m.width, m.height) == (604, 307)
    assert m.resolution == pytest.approx(0.05)
    assert m.origin == pytest.approx((0.0, 0.0, 0.0))


# (yaml, image row, image column, the byte there); each byte differs from the one in the
# mirrored row height - 1 - row, so an unflipped or wrongly flipped map fails.
WARD_CELLS = [
    (WARD, 0, 3, 0), (WARD, 3, 2, 0), (WARD, 0, 6, 205), (WARD, 3, 0, 205),
    (WARD, 1, 2, 254), (WARD, 0, 5, 254), (WARD, 4, 6, 128),
    (WARD_LENIENT, 0, 3, 0), (WARD_LENIENT, 3, 0, 205), (WARD_LENIENT, 1, 2, 254),
    (WARD_LENIENT, 4, 6, 128),
]
SHARED_CELLS = [
    (TB3, 132, 178, 0), (TB3, 163, 225, 0),
    (TB3, 160, 177, 205), (TB3, 239, 236, 205),
    (TB3, 133, 180, 254), (TB3, 225, 180, 254),
    (DEPOT, 0, 157, 0), (DEPOT, 303, 379, 0),
    (DEPOT, 5, 598, 205), (DEPOT, 306, 582, 205),
    (DEPOT, 0, 226, 254), (DEPOT, 303, 31, 254),
]
# free_thresh 0.196 (tb3_sandbox, ward), so 205 (occ 0.19608) is unknown; free_thresh 0.25
# (depot, ward_lenient), so 205 is free. 0 is occupied (occ 1.0), 254 free (occ 0.0039) and
# 128 unknown (occ 0.498) in all.
EXPECTED_BY_BYTE = {TB3: {0: 100, 205: -1, 254: 0}, DEPOT: {0: 100, 205: 0, 254: 0},
                    WARD: {0: 100, 205: -1, 254: 0, 128: -1},
                    WARD_LENIENT: {0: 100, 205: 0, 254: 0, 128: -1}}


def check_known_cell(yaml_path, row, col, byte):
    meta, image = image_of(yaml_path)
    width, height, rows = read_pgm(image)
    assert rows[row][col] == byte
    assert rows[height - 1 - row][col] != byte
    expected = expected_trinary(byte, meta['occupied_thresh'], meta['free_thresh'])
    assert expected == EXPECTED_BY_BYTE[yaml_path][byte]

    m = load_map_yaml(yaml_path)
    assert m.values[height - 1 - row, col] == expected
    # values.ravel() is OccupancyGrid.data: index = width * (height - 1 - row) + col.
    assert m.values.ravel()[width * (height - 1 - row) + col] == expected


@pytest.mark.parametrize('yaml_path,row,col,byte', WARD_CELLS)
def test_known_cells(yaml_path, row, col, byte):
    check_known_cell(yaml_path, row, col, byte)


@needs_shared_maps
@pytest.mark.parametrize('yaml_path,row,col,byte', SHARED_CELLS)
def test_known_cells_of_nav2_maps(yaml_path, row, col, byte):
    check_known_cell(yaml_path, row, col, byte)


def check_whole_map(yaml_path):
    meta, image = image_of(yaml_path)
    width, height, rows = read_pgm(image)
    table = {b: expected_trinary(b, meta['occupied_thresh'], meta['free_thresh'])
             for b in range(256)}
    expected = np.array([[table[b] for b in rows[height - 1 - y]] for y in range(height)],
                        dtype=np.int8)
    m = load_map_yaml(yaml_path)
    assert np.array_equal(m.values, expected)
    assert m.values.ravel().tolist() == expected.ravel().tolist()
    occupied = sum(row.count(0) for row in rows)
    assert int((m.values == 100).sum()) == occupied


@pytest.mark.parametrize('yaml_path', [WARD, WARD_LENIENT])
def test_whole_map_matches_raw_bytes(yaml_path):
    check_whole_map(yaml_path)


@needs_shared_maps
@pytest.mark.parametrize('yaml_path', [TB3, DEPOT])
def test_whole_nav2_map_matches_raw_bytes(yaml_path):
    check_whole_map(yaml_path)


@needs_shared_maps
def test_empty_room_image_is_missing():
    with pytest.raises(MapFileError) as info:
        load_map_yaml(EMPTY_ROOM)
    message = str(info.value)
    assert 'cannot be read as an image' in message
    assert os.path.join(SHARED_MAPS, 'empty.pgm') in message
    assert 'empty_room.yaml' in message


def test_error_pickles():
    error = MapFileError('/x/map.yaml', 'broken', IMAGE)
    copy = pickle.loads(pickle.dumps(error))
    assert str(copy) == str(error)
    assert (copy.path, copy.problem, copy.part) == ('/x/map.yaml', 'broken', IMAGE)


# --- save_map -------------------------------------------------------------------------------

def test_round_trip_trinary(tmp_path):
    rng = np.random.default_rng(7)
    values = rng.choice(np.array([-1, 0, 100], dtype=np.int8), size=(9, 13))
    path = str(tmp_path / 'saved.yaml')
    save_map(values, 0.1, (1.5, -2.25, 0.5), path)
    m = load_map_yaml(path)
    assert np.array_equal(m.values, values)
    assert m.resolution == 0.1
    assert m.origin == (1.5, -2.25, 0.5)
    # map_saver's levels, top image row = last grid row.
    width, height, rows = read_pgm(str(tmp_path / 'saved.pgm'))
    assert (width, height) == (13, 9)
    levels = {-1: 205, 0: 254, 100: 0}
    assert list(rows[0]) == [levels[v] for v in values[-1].tolist()]
    assert list(rows[-1]) == [levels[v] for v in values[0].tolist()]
    with open(path) as stream:
        meta = yaml.safe_load(stream)
    assert meta == {'image': 'saved.pgm', 'mode': 'trinary', 'resolution': 0.1,
                    'origin': [1.5, -2.25, 0.5], 'negate': 0, 'occupied_thresh': 0.65,
                    'free_thresh': 0.196}


def test_trinary_save_thresholds_like_map_saver(tmp_path):
    values = np.arange(-2, 102, dtype=np.int16).reshape(8, 13)
    path = str(tmp_path / 'levels.yaml')
    save_map(values, 0.05, (0, 0, 0), path)
    m = load_map_yaml(path)
    # map_saver's rule with free 0.196 and occupied 0.65: v <= rint(19.6) = 20 is free (254),
    # v >= 65 occupied (0), the rest and anything outside 0..100 unknown (205).
    expected = np.where(values < 0, -1, np.where(values <= 20, 0, np.where(
        values >= 65, 100, -1)))
    expected[values > 100] = -1
    assert np.array_equal(m.values, expected)


@pytest.mark.parametrize('mode', ['scale', 'raw'])
def test_round_trip_scale_and_raw(tmp_path, mode):
    values = np.arange(-1, 101, dtype=np.int8).reshape(6, 17)
    path = str(tmp_path / f'{mode}.yaml')
    save_map(values, 0.25, (-3.0, 4.0, -1.0), path, mode=mode)
    assert os.path.exists(str(tmp_path / (f'{mode}.png' if mode == 'scale' else f'{mode}.pgm')))
    m = load_map_yaml(path)
    assert np.array_equal(m.values, values)
    assert m.origin == (-3.0, 4.0, -1.0)


def test_save_map_rejects_bad_arguments(tmp_path):
    path = str(tmp_path / 'bad.yaml')
    with pytest.raises(ValueError):
        save_map(np.zeros(5, dtype=np.int8), 0.05, (0, 0, 0), path)
    with pytest.raises(ValueError):
        save_map(np.zeros((2, 2), dtype=np.int8), 0.0, (0, 0, 0), path)
    with pytest.raises(ValueError):
        save_map(np.zeros((2, 2), dtype=np.int8), 0.05, (0, 0), path)
    with pytest.raises(ValueError):
        save_map(np.zeros((2, 2), dtype=np.int8), 0.05, (0, 0, 0), path, mode='bogus')
    with pytest.raises(ValueError):
        save_map(np.array([[0.0, np.inf]]), 0.05, (0, 0, 0), path)
    with pytest.raises(ValueError):
        save_map(np.array([[0.5, 1.0]]), 0.05, (0, 0, 0), path)
    assert not os.path.exists(path)


# --- modes on synthetic images --------------------------------------------------------------

def test_trinary_and_negate(tmp_path):
    # Top image row first; grid row 0 is the bottom row [205, 254, 255].
    pixels = np.array([[0, 50, 128], [205, 254, 255]], dtype=np.uint8)
    Image.fromarray(pixels).save(str(tmp_path / 'img.pgm'))
    plain = write_yaml(tmp_path / 'plain.yaml', image='img.pgm', occupied_thresh=0.65,
                       free_thresh=0.196)
    negated = write_yaml(tmp_path / 'neg.yaml', image='img.pgm', occupied_thresh=0.65,
                         free_thresh=0.196, negate=1)
    # occ = 1 - v/255: 0 -> 1.0, 50 -> 0.804, 128 -> 0.498, 205 -> 0.19608 (not < 0.196),
    # 254 -> 0.0039, 255 -> 0.0.
    assert load_map_yaml(plain).values.tolist() == [[-1, 0, 0], [100, 100, -1]]
    # negate: occ = v/255: 0 -> 0.0, 50 -> 0.19608, 128 -> 0.502, 205 -> 0.804, 254, 255 -> ~1.
    assert load_map_yaml(negated).values.tolist() == [[100, 100, 100], [0, -1, -1]]


def test_negate_as_boolean(tmp_path):
    Image.fromarray(np.array([[0, 255]], dtype=np.uint8)).save(str(tmp_path / 'img.pgm'))
    path = write_yaml(tmp_path / 'map.yaml', image='img.pgm', negate=True)
    assert load_map_yaml(path).values.tolist() == [[0, 100]]


def _rgba_image(tmp_path):
    pixels = np.array([
        [[255, 255, 255, 255], [0, 0, 0, 255], [128, 128, 128, 255], [100, 100, 100, 255]],
        [[180, 180, 180, 255], [200, 200, 200, 255], [255, 0, 0, 255], [255, 255, 0, 255]],
        [[0, 0, 0, 0], [0, 0, 0, 254], [255, 255, 255, 0], [128, 128, 128, 255]],
    ], dtype=np.uint8)
    Image.fromarray(pixels).save(str(tmp_path / 'img.png'))


def test_scale_mode(tmp_path):
    _rgba_image(tmp_path)
    path = write_yaml(tmp_path / 'map.yaml', mode='scale')
    # occupied_thresh 0.65, free_thresh 0.25, occ = 1 - mean(r, g, b) / 255; opaque only.
    #   white -> 0; black -> 100; 128: occ 0.49804 -> rint(62.01) = 62;
    #   100: occ 0.60784 -> rint(89.46) = 89; 180: occ 0.29412 -> rint(11.03) = 11;
    #   200: occ 0.21569 < 0.25 -> 0; red: occ 0.66667 > 0.65 -> 100;
    #   yellow: occ 0.33333 -> rint(20.83) = 21; any alpha below 255 -> -1.
    top_to_bottom = [[0, 100, 62, 89], [11, 0, 100, 21], [-1, -1, -1, 62]]
    assert load_map_yaml(path).values.tolist() == top_to_bottom[::-1]


def test_scale_mode_without_alpha_and_case(tmp_path):
    Image.fromarray(np.array([[128, 255, 0]], dtype=np.uint8)).save(str(tmp_path / 'g.pgm'))
    path = write_yaml(tmp_path / 'map.yaml', image='g.pgm', mode='Scale', negate=0)
    assert load_map_yaml(path).values.tolist() == [[62, 0, 100]]


def test_trinary_averages_alpha_in(tmp_path):
    _rgba_image(tmp_path)
    path = write_yaml(tmp_path / 'map.yaml', mode='trinary')
    # shade = (r + g + b + a) / 4 / 255:
    #   white opaque 1.0 -> 0; black opaque 0.25 -> occ 0.75 -> 100;
    #   128 opaque 0.6265 -> occ 0.3735 -> -1; 100 opaque 0.5441 -> occ 0.4559 -> -1;
    #   180 opaque 0.7794 -> occ 0.2206 -> 0; 200 opaque 0.8382 -> 0;
    #   red opaque 0.5 -> occ 0.5 -> -1; yellow opaque 0.75 -> occ 0.25 (not < 0.25) -> -1;
    #   black alpha 0 -> occ 1 -> 100; black alpha 254 -> occ 0.751 -> 100;
    #   white alpha 0 -> 0.75 -> occ 0.25 -> -1; 128 opaque -> -1.
    top_to_bottom = [[0, 100, -1, -1], [0, 0, -1, -1], [100, 100, -1, -1]]
    assert load_map_yaml(path).values.tolist() == top_to_bottom[::-1]


def test_raw_mode(tmp_path):
    Image.fromarray(np.array([[0, 1, 50, 100, 101, 255]], dtype=np.uint8)).save(
        str(tmp_path / 'raw.pgm'))
    for negate in (0, 1):
        path = write_yaml(tmp_path / 'map.yaml', image='raw.pgm', mode='raw', negate=negate)
        assert load_map_yaml(path).values.tolist() == [[0, 1, 50, 100, -1, -1]]
    # Colour: round(mean * 255 / 255): (10, 20, 31) -> 20.33 -> 20; (10, 20, 32) -> 20.67 -> 21;
    # alpha plays no part in raw mode.
    rgba = np.array([[[10, 20, 31, 255], [10, 20, 32, 0]]], dtype=np.uint8)
    Image.fromarray(rgba).save(str(tmp_path / 'raw.png'))
    path = write_yaml(tmp_path / 'map.yaml', image='raw.png', mode='RAW')
    assert load_map_yaml(path).values.tolist() == [[20, 21]]


def test_thresholds_are_not_checked_like_map_server(tmp_path):
    # map_server's loader accepts any thresholds; trinary tests occupied first.
    Image.fromarray(np.array([[255, 205, 0]], dtype=np.uint8)).save(str(tmp_path / 'g.pgm'))
    path = write_yaml(tmp_path / 'map.yaml', image='g.pgm', occupied_thresh=0.1,
                      free_thresh=0.9)
    assert load_map_yaml(path).values.tolist() == [[0, 100, 100]]
    path = write_yaml(tmp_path / 'map.yaml', image='g.pgm', occupied_thresh=1.5,
                      free_thresh=-0.5)
    assert load_map_yaml(path).values.tolist() == [[-1, -1, -1]]


def test_scale_mode_undefined_thresholds(tmp_path):
    Image.fromarray(np.array([[255, 128]], dtype=np.uint8)).save(str(tmp_path / 'g.pgm'))
    path = write_yaml(tmp_path / 'map.yaml', image='g.pgm', mode='scale', free_thresh='.nan')
    with pytest.raises(MapFileError, match='undefined'):
        load_map_yaml(path)


def test_image_path_relative_to_yaml_and_absolute(tmp_path):
    os.mkdir(str(tmp_path / 'maps'))
    Image.fromarray(np.array([[0]], dtype=np.uint8)).save(str(tmp_path / 'maps' / 'g.pgm'))
    relative = write_yaml(tmp_path / 'maps' / 'rel.yaml', image='g.pgm')
    absolute = write_yaml(tmp_path / 'abs.yaml', image=str(tmp_path / 'maps' / 'g.pgm'))
    assert load_map_yaml(relative).values.tolist() == [[100]]
    assert load_map_yaml(absolute).values.tolist() == [[100]]
    cwd = os.getcwd()
    try:
        os.chdir(str(tmp_path / 'maps'))
        assert load_map_yaml('rel.yaml').values.tolist() == [[100]]
    finally:
        os.chdir(cwd)


def test_numbers_as_yaml_cpp_reads_them(tmp_path):
    # PyYAML leaves 5e-2 a string (YAML 1.1 wants a dot); yaml-cpp reads it as 0.05.
    Image.fromarray(np.array([[0]], dtype=np.uint8)).save(str(tmp_path / 'g.pgm'))
    path = tmp_path / 'map.yaml'
    path.write_text('image: g.pgm\nresolution: 5e-2\norigin: [1, "2.5", -3]\nnegate: "0"\n'
                    'occupied_thresh: 0.65\nfree_thresh: 0.25\n')
    m = load_map_yaml(str(path))
    assert m.resolution == 0.05
    assert m.origin == (1.0, 2.5, -3.0)


# --- malformed files ------------------------------------------------------------------------

@pytest.mark.parametrize('change,words', [
    ({'resolution': None}, ["missing required key 'resolution'"]),
    ({'image': None}, ["missing required key 'image'"]),
    ({'negate': None}, ["'negate'"]),
    ({'free_thresh': None}, ["'free_thresh'"]),
    ({'mode': 'bogus'}, ["unknown 'mode'; map_server knows"]),
    ({'mode': 3}, ["unknown 'mode'"]),
    ({'image': ['a.png', 'b.png']}, ["'image' must be a file name"]),
    ({'image': 123}, ["'image' must be a file name"]),
    ({'image': ''}, ["'image' is empty"]),
    ({'resolution': 'fine'}, ["'resolution' must be a number"]),
    ({'resolution': True}, ["'resolution' must be a number"]),
    ({'resolution': -0.05}, ["'resolution' must be a positive"]),
    ({'origin': [0.0, 0.0]}, ["'origin' must have 3 elements"]),
    ({'origin': 'here'}, ["'origin' must be a list"]),
    ({'origin': [0.0, 'x', 0.0]}, ["'origin' elements"]),
    ({'negate': 0.5}, ["'negate'"]),
    ({'occupied_thresh': [1]}, ["'occupied_thresh' must be a number"]),
])
def test_malformed_keys(tmp_path, change, words):
    _rgba_image(tmp_path)
    path = write_yaml(tmp_path / 'map.yaml', **change)
    with pytest.raises(MapFileError) as info:
        load_map_yaml(path)
    for word in words:
        assert word in str(info.value)
    assert path in str(info.value)


@pytest.mark.parametrize('text', [
    'image: [unclosed\nresolution: 0.05\n',
    '{{{ this is not yaml',
    'image: a.png\n\tresolution: 0.05\n',
    '- just\n- a list\n',
    'plain words',
    '',
    'when: 2001-02-30\n',
])
def test_not_yaml_or_not_a_mapping(tmp_path, text):
    path = tmp_path / 'map.yaml'
    path.write_text(text)
    with pytest.raises(MapFileError, match='map.yaml'):
        load_map_yaml(str(path))


SECRET = 'hunter2'


@pytest.mark.parametrize('text', [
    f'DB_PASSWORD={SECRET}\n',
    f'root:x:0:0:{SECRET}:/root:/bin/bash\n',
    f'key: [{SECRET}\n',
    f'a: b\n\t{SECRET}: c\n',
    f'image: a.png\nresolution: {SECRET}\n',
    f'image: a.png\nresolution: 0.05\norigin: {SECRET}\n',
    f'image: a.png\nresolution: 0.05\norigin: [0, {SECRET}, 0]\n',
    f'image: a.png\nresolution: 0.05\norigin: [0, 0, 0]\nfree_thresh: 0.2\n'
    f'occupied_thresh: 0.6\nmode: {SECRET}\n',
    f'image: a.png\nresolution: 0.05\norigin: [0, 0, 0]\nfree_thresh: 0.2\n'
    f'occupied_thresh: 0.6\nnegate: {SECRET}\n',
    f'image: [{SECRET}]\n',
    f'when: 2001-02-30 # {SECRET}\n',
])
def test_a_refusal_names_the_file_and_the_problem_never_its_contents(tmp_path, text):
    path = tmp_path / 'secrets.env'
    path.write_text(text)
    with pytest.raises(MapFileError) as info:
        load_map_yaml(str(path))
    assert str(path) in str(info.value) and SECRET not in str(info.value), str(info.value)


@pytest.mark.parametrize('resolution', ['1e-320', '1e300', '1e39', '-1e-45'])
def test_a_resolution_float32_cannot_hold_is_refused(tmp_path, resolution):
    _rgba_image(tmp_path)
    path = write_yaml(tmp_path / 'map.yaml', resolution=float(resolution))
    with pytest.raises(MapFileError, match="'resolution' must be a positive number"):
        load_map_yaml(path)


def test_binary_yaml_file(tmp_path):
    path = tmp_path / 'map.yaml'
    path.write_bytes(b'\x89PNG\r\n\x1a\n\x00\xff\xfe')
    with pytest.raises(MapFileError):
        load_map_yaml(str(path))


def test_missing_yaml_and_directories(tmp_path):
    # Missing, a folder, a FIFO, unreadable: one reason, so a refusal does not say which.
    os.mkfifo(tmp_path / 'fifo.yaml')
    locked = tmp_path / 'locked.yaml'
    locked.write_text('image: a.png\n')
    locked.chmod(0)
    for name in ('nowhere.yaml', 'nul\x00.yaml', '', 'fifo.yaml', 'locked.yaml'):
        with pytest.raises(MapFileError) as info:
            load_map_yaml(str(tmp_path / name))
        assert info.value.problem == 'cannot be read as a map: there is no readable regular ' \
            'file there' or os.geteuid() == 0 and name == 'locked.yaml'
    os.mkdir(str(tmp_path / 'img.png'))
    with pytest.raises(MapFileError, match='cannot be read as an image: there is no readable'):
        load_map_yaml(write_yaml(tmp_path / 'map.yaml'))


def test_each_error_says_which_part_failed(tmp_path):
    # The parts map_server's LoadMap tells apart: no YAML, its content, or its image.
    def part(path):
        with pytest.raises(MapFileError) as info:
            load_map_yaml(str(path))
        return info.value.part

    assert part(tmp_path / 'nowhere.yaml') == MISSING
    assert part(tmp_path) == MISSING  # as map_server: a YAML it cannot open does not exist
    (tmp_path / 'words.yaml').write_text('plain words')
    assert part(tmp_path / 'words.yaml') == METADATA
    (tmp_path / 'no_res.yaml').write_text('image: img.png\norigin: [0, 0, 0]\n')
    assert part(tmp_path / 'no_res.yaml') == METADATA
    assert part(write_yaml(tmp_path / 'map.yaml')) == IMAGE  # img.png is not there yet
    (tmp_path / 'img.png').write_bytes(b'garbage')
    assert part(tmp_path / 'map.yaml') == IMAGE


@pytest.mark.parametrize('blob', [
    b'', b'garbage', b'P5\n4 4\n255\n\x00\x00', b'\x89PNG\r\n\x1a\n' + b'\x00' * 30,
    b'P5\n0 0\n255\n',
])
def test_unreadable_image(tmp_path, blob):
    (tmp_path / 'img.png').write_bytes(blob)
    with pytest.raises(MapFileError, match='cannot be read as an image'):
        load_map_yaml(write_yaml(tmp_path / 'map.yaml'))


# --- fuzzing ----------------------------------------------------------------------------------

KEYS = ['image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh', 'mode']
SCALARS = (st.none() | st.booleans() | st.integers(-2 ** 70, 2 ** 70) | st.floats()
           | st.text(max_size=12) | st.sampled_from(
               ['img.bin', 'trinary', 'scale', 'raw', 'RAW', '0.05', '1e-3', '.nan', 'yes',
                '-.inf', '0x10', '', '/', '..', 'nonexistent.pgm']))
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4)
                      | st.dictionaries(st.text(max_size=5), inner, max_size=3), max_leaves=8)
GOOD = {'image': 'img.bin', 'resolution': 0.05, 'origin': [0.0, 0.0, 0.0], 'negate': 0,
        'occupied_thresh': 0.65, 'free_thresh': 0.25}


@st.composite
def yaml_texts(draw):
    """YAML-ish bytes: mostly near-valid map files with broken keys, some plain garbage."""
    kind = draw(st.integers(0, 6))
    if kind == 0:
        return draw(st.binary(max_size=200))
    if kind == 1:
        return draw(st.text(max_size=200)).encode('utf-8', 'surrogatepass')
    doc = dict(GOOD)
    if kind >= 5:  # a valid file with any mode, negate and thresholds
        doc['mode'] = draw(st.sampled_from(['trinary', 'scale', 'raw', 'Scale']))
        doc['negate'] = draw(st.sampled_from([0, 1, True, False]))
        doc['occupied_thresh'] = draw(st.floats(-0.5, 1.5) | st.just(float('nan')))
        doc['free_thresh'] = draw(st.floats(-0.5, 1.5) | st.just(float('nan')))
        return yaml.safe_dump(doc).encode('utf-8')
    for key in draw(st.lists(st.sampled_from(KEYS), max_size=4)):
        if draw(st.booleans()):
            doc.pop(key, None)
        else:
            doc[key] = draw(VALUES)
    if kind == 4:
        doc[draw(st.text(max_size=6))] = draw(VALUES)
    text = yaml.safe_dump(doc, default_flow_style=draw(st.sampled_from([None, True, False])))
    if draw(st.booleans()):
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.text(max_size=6)) + text[cut + draw(st.integers(0, 4)):]
    return text.encode('utf-8', 'surrogatepass')


@st.composite
def image_blobs(draw):
    """Image-file bytes: random, PGM-like headers, or real small images, maybe truncated."""
    kind = draw(st.integers(0, 5))
    if kind == 0:
        return draw(st.binary(max_size=300))
    if kind == 1:
        width, height = draw(st.integers(0, 40)), draw(st.integers(0, 40))
        maxval = draw(st.sampled_from([1, 100, 255, 256, 65535, 0, 70000]))
        header = b'P%d\n%d %d\n%d\n' % (draw(st.sampled_from([2, 5, 6])), width, height, maxval)
        return header + draw(st.binary(max_size=width * height * 2 + 8))
    mode = draw(st.sampled_from(['L', 'LA', 'RGB', 'RGBA', 'P', '1', 'I;16', 'I', 'F']))
    width, height = draw(st.integers(1, 12)), draw(st.integers(1, 12))
    seed = draw(st.integers(0, 2 ** 32 - 1))
    bands = len(Image.new(mode, (1, 1)).getbands())
    noise = np.random.default_rng(seed).integers(0, 256, size=(height, width, bands),
                                                 dtype=np.uint8)
    img = Image.frombytes('L' if bands == 1 else mode, (width, height), noise.tobytes())
    if bands == 1 and mode != 'L':
        img = img.convert(mode)
    fmt = draw(st.sampled_from(['PNG', 'TIFF', 'BMP', 'GIF', 'PPM']))
    out = io.BytesIO()
    try:
        img.save(out, fmt)
    except (OSError, ValueError, KeyError):
        img.convert('RGB').save(out, 'PNG')
    data = out.getvalue()
    if kind == 3:
        data = data[:draw(st.integers(0, len(data)))]
    return data


@pytest.mark.filterwarnings('ignore::UserWarning:PIL.TiffImagePlugin')  # corrupt TIFF tags
@settings(max_examples=examples(400), deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(yaml_texts(), image_blobs(), st.integers(0, 4).map(bool))
def test_fuzz_only_map_file_errors(yaml_bytes, image_bytes, write_image):
    with tempfile.TemporaryDirectory() as folder:
        yaml_path = os.path.join(folder, 'map.yaml')
        with open(yaml_path, 'wb') as stream:
            stream.write(yaml_bytes)
        if write_image:
            with open(os.path.join(folder, 'img.bin'), 'wb') as stream:
                stream.write(image_bytes)
        try:
            m = load_map_yaml(yaml_path)
        except MapFileError as error:
            assert yaml_path in str(error)
            event(f'MapFileError: {error.problem.split(" ")[0]}')
            return
        event('loaded')
        assert m.values.dtype == np.int8
        assert m.values.ndim == 2 and m.width > 0 and m.height > 0
        assert int(m.values.min()) >= -1 and int(m.values.max()) <= 100
        assert m.resolution > 0 and len(m.origin) == 3


@settings(max_examples=examples(150), deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.integers(0, 2 ** 32 - 1),
       st.sampled_from(['trinary', 'scale', 'raw']))
def test_fuzz_round_trip(height, width, seed, mode):
    rng = np.random.default_rng(seed)
    if mode == 'trinary':
        values = rng.choice(np.array([-1, 0, 100]), size=(height, width))
    else:
        values = rng.integers(-1, 101, size=(height, width))
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, 'm.yaml')
        save_map(values.astype(np.int8), 0.05, (0.0, 0.0, 0.0), path, mode=mode)
        assert np.array_equal(load_map_yaml(path).values, values)
