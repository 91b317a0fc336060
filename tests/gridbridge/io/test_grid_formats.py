"""Grid map files: the Moving AI benchmarks parse, writers round-trip, bad files are named."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from helpers.benchdata import (
    ALL_MAPS,
    BENCH,
    FILES,
    LARGE_MAPS,
    OLD_STYLE,
    SMALL_MAPS,
    load_grid,
    load_scenarios,
    map_path,
    requires_benchmarks,
    scen_path,
    tolerance,
)
from PIL import Image

from gridbridge import (
    OccupancyGrid,
    Scenario,
    read_image,
    read_movingai,
    read_ros,
    read_scenarios,
    write_image,
    write_movingai,
    write_ros,
)
from polyplan import InvalidMapError, InvalidOptionError

# -- the benchmark files ----------------------------------------------------------------------


def header_dims(path) -> tuple[int, int]:
    lines = path.read_text().splitlines()
    return int(lines[1].split()[1]), int(lines[2].split()[1])


@requires_benchmarks
@pytest.mark.parametrize("name", ALL_MAPS)
def test_benchmark_map_and_scenarios_parse(name):
    grid = load_grid(name)
    height, width = header_dims(map_path(name))
    assert grid.shape == (height, width)
    assert (grid.resolution, grid.origin) == (1.0, (0.0, 0.0))
    assert 0 < grid.blocked.sum() < grid.blocked.size
    scens = load_scenarios(name)
    assert len(scens) > 100
    assert {s.map_name for s in scens} == {map_path(name).name}
    assert {(s.width, s.height) for s in scens} == {(width, height)}
    starts = np.array([s.start_cell for s in scens])
    goals = np.array([s.goal_cell for s in scens])
    assert grid.is_free(starts).all() and grid.is_free(goals).all()
    # The optimal length is never below the octile distance (the obstacle-free optimum).
    d = np.abs(starts - goals)
    octile = d.max(axis=1) - d.min(axis=1) + math.sqrt(2) * d.min(axis=1)
    lengths = np.array([s.optimal_length for s in scens])
    tol = np.array([tolerance(name, v) for v in lengths])
    assert (lengths >= octile - tol - 1e-9).all()


@requires_benchmarks
def test_every_benchmark_file_is_listed():
    found = {p.relative_to(BENCH / "movingai").as_posix()
             for p in (BENCH / "movingai").rglob("*") if p.suffix in (".map", ".scen")}
    listed = {f for pair in FILES.values() for f in pair}
    assert found == listed
    assert sorted(SMALL_MAPS + LARGE_MAPS) == sorted(FILES)


@requires_benchmarks
def test_scenario_points_and_cells_follow_the_grid_convention():
    grid = load_grid("arena")
    s = load_scenarios("arena")[0]
    assert (s.start, s.goal, s.optimal_length) == ((1, 11), (1, 12), 1.0)
    assert s.start_cell == (11, 1) and s.start_point == (1.5, 11.5)
    assert grid.world_to_cell(s.start_point).tolist() == list(s.start_cell)
    _, cell = grid.check_point(s.goal_point)
    assert cell == s.goal_cell


@requires_benchmarks
def test_old_scenarios_keep_the_map_base_name():
    raw = scen_path("IceFloes").read_text().splitlines()[1]
    assert raw.split("\t")[1] == "maps/sc1/IceFloes.map"
    s = load_scenarios("IceFloes")[0]
    assert s.map_name == "IceFloes.map" and s.bucket == 1


@requires_benchmarks
def test_crlf_berlin_map_parses_like_its_lf_twin(tmp_path):
    raw = map_path("Berlin_1_256").read_bytes()
    assert b"\r\n" in raw
    lf = tmp_path / "Berlin_lf.map"
    lf.write_bytes(raw.replace(b"\r\n", b"\n"))
    crlf = load_grid("Berlin_1_256")
    assert crlf.shape == (256, 256)
    assert np.array_equal(crlf.blocked, read_movingai(lf).blocked)


@requires_benchmarks
def test_zero_length_queries_read():
    zero = [s for s in load_scenarios("random512-10-0") if s.optimal_length == 0]
    assert len(zero) == 3 and all(s.start == s.goal for s in zero)


def test_tolerance_follows_the_readme():
    assert tolerance("arena2", 100.0) == pytest.approx(1e-6 + 3e-8)
    assert tolerance("maps/dao/arena.map.scen", 100.0) == pytest.approx(1e-3)
    assert tolerance("room-32-32-4-random-1.scen", 0.0) == pytest.approx(1e-6)
    assert OLD_STYLE == {"arena", "brc202d", "IceFloes"}
    with pytest.raises(KeyError, match="no Moving AI benchmark"):
        tolerance("den312d", 1.0)


# -- round trips ------------------------------------------------------------------------------


def grids():
    rng = np.random.default_rng(7)
    yield OccupancyGrid(rng.random((13, 21)) < 0.3)
    yield OccupancyGrid(rng.random((1, 5)) < 0.5)
    yield OccupancyGrid(np.zeros((0, 0), bool))
    yield OccupancyGrid(np.ones((2, 3), bool))


@pytest.mark.parametrize("grid", list(grids()), ids=lambda g: "x".join(map(str, g.shape)))
def test_movingai_round_trip(tmp_path, grid):
    path = write_movingai(grid, tmp_path / "g.map")
    back = read_movingai(path)
    assert back.shape == grid.shape and np.array_equal(back.blocked, grid.blocked)


def test_movingai_terrain_letters_and_passable(tmp_path):
    path = tmp_path / "terrain.map"
    path.write_text("type octile\nheight 1\nwidth 7\nmap\n.G@OTSW\n")
    assert read_movingai(path).blocked.tolist() == [[False, False, True, True, True, False,
                                                    True]]
    wet = read_movingai(path, passable=".GSW")
    assert wet.blocked.tolist() == [[False, False, True, True, True, False, False]]
    path.write_text("type octile\nheight 1\nwidth 2\nmap\n.+\n")
    assert read_movingai(path, passable=".+").free.all()
    with pytest.raises(InvalidOptionError, match="passable"):
        read_movingai(path, passable=[".", "ab"])


def test_movingai_width_before_height_and_trailing_blank_lines(tmp_path):
    path = tmp_path / "swapped.map"
    path.write_text("type octile\nwidth 3\nheight 2\nmap\n..@\n...\n\n\n")
    assert read_movingai(path).blocked.tolist() == [[False, False, True], [False] * 3]


@pytest.mark.parametrize("grid", list(grids())[:2], ids=["13x21", "1x5"])
def test_ros_round_trip(tmp_path, grid):
    placed = OccupancyGrid(grid.blocked, resolution=0.05, origin=(-12.5, 3.25))
    yaml_path = write_ros(placed, tmp_path / "floor.yaml")
    assert (tmp_path / "floor.pgm").read_bytes().startswith(b"P5\n")
    back = read_ros(yaml_path)
    assert np.array_equal(back.blocked, placed.blocked)
    assert (back.resolution, back.origin) == (0.05, (-12.5, 3.25))


def test_ros_image_names_that_need_quotes(tmp_path):
    grid = OccupancyGrid(np.array([[0, 1]], bool))
    yaml_path = write_ros(grid, tmp_path / "my map: #1.yaml")
    assert np.array_equal(read_ros(yaml_path).blocked, grid.blocked)


def write_yaml(path, image="map.pgm", **over):
    keys = {"image": image, "resolution": 0.1, "origin": "[1.0, 2.0, 0.0]", "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}
    keys.update(over)
    path.write_text("".join(f"{k}: {v}\n" for k, v in keys.items() if v is not None))
    return path


# Image rows, top first: ROS occupancy p = 1 - v/255 (or v/255 negated).
PIXELS = np.array([[0, 100, 254, 255],
                   [200, 205, 230, 60]], np.uint8)


def expected_free(pixels, maxval, *, negate, free_t):
    v = pixels.astype(float) / maxval
    p = v if negate else 1 - v
    return (p < free_t)[::-1]


@pytest.mark.parametrize("negate", [0, 1])
@pytest.mark.parametrize("thresholds", [(0.65, 0.196), (0.9, 0.5), (0.3, 0.3)])
def test_ros_negate_and_thresholds(tmp_path, negate, thresholds):
    occ_t, free_t = thresholds
    (tmp_path / "map.pgm").write_bytes(b"P5\n# a comment\n4 2\n255\n" + PIXELS.tobytes())
    yaml_path = write_yaml(tmp_path / "map.yaml", negate=negate, occupied_thresh=occ_t,
                           free_thresh=free_t)
    grid = read_ros(yaml_path)
    assert grid.shape == (2, 4) and grid.origin == (1.0, 2.0) and grid.resolution == 0.1
    assert np.array_equal(grid.free, expected_free(PIXELS, 255, negate=negate, free_t=free_t))


def test_ros_unknown_cells_are_blocked(tmp_path):
    # 205 is map_saver's "unknown" grey: p = 0.196..., between the default thresholds.
    (tmp_path / "map.pgm").write_bytes(b"P5 3 1 255 " + bytes([254, 205, 0]))
    grid = read_ros(write_yaml(tmp_path / "map.yaml"))
    assert grid.blocked.tolist() == [[False, True, True]]


def test_ros_plain_and_16_bit_pgm(tmp_path):
    plain = "P2\n4 2\n# comment\n255\n" + "\n".join(" ".join(map(str, r)) for r in PIXELS)
    (tmp_path / "plain.pgm").write_text(plain + "\n")
    g = read_ros(write_yaml(tmp_path / "plain.yaml", image="plain.pgm"))
    assert np.array_equal(g.free, expected_free(PIXELS, 255, negate=0, free_t=0.196))
    wide = PIXELS.astype(">u2") * 257
    (tmp_path / "wide.pgm").write_bytes(b"P5\n4 2\n65535\n" + wide.tobytes())
    g16 = read_ros(write_yaml(tmp_path / "wide.yaml", image="wide.pgm"))
    assert np.array_equal(g16.free, g.free)
    (tmp_path / "wide2.pgm").write_text("P2 2 1 1000 999 10")
    g2 = read_ros(write_yaml(tmp_path / "wide2.yaml", image="wide2.pgm"))
    assert g2.free.tolist() == [[True, False]]


def test_ros_png_image_modes_and_absolute_path(tmp_path):
    rgba = np.zeros((1, 3, 4), np.uint8)
    rgba[0, :, :3] = [[255, 255, 255], [250, 250, 250], [0, 0, 0]]
    rgba[0, :, 3] = [255, 0, 255]
    png = tmp_path / "img" / "map.png"
    png.parent.mkdir()
    Image.fromarray(rgba, "RGBA").save(png)
    assert read_ros(write_yaml(tmp_path / "a.yaml", image=str(png))).free.tolist() == [
        [True, True, False]]
    # In scale mode a transparent pixel is unknown, hence blocked.
    scale = read_ros(write_yaml(tmp_path / "b.yaml", image="img/map.png", mode="scale"))
    assert scale.free.tolist() == [[True, False, False]]


def test_ros_scale_mode_keeps_graded_occupancy_free(tmp_path):
    # A Nav2-style mask: grey levels between the thresholds are graded values (map_server
    # gives them 1..99), not unknown; only p > occupied_thresh (0.65) is blocked.
    grey = np.array([[254, 205, 160, 120, 80, 0]], np.uint8)  # p = 0.004 .. 1
    Image.fromarray(grey, "L").save(tmp_path / "mask.png")
    scale = read_ros(write_yaml(tmp_path / "s.yaml", image="mask.png", mode="scale"))
    p = 1 - grey / 255
    assert scale.free.tolist() == (p <= 0.65).tolist()
    assert scale.free.tolist() == [[True, True, True, True, False, False]]
    # The same image in trinary mode: everything between the thresholds is unknown.
    tri = read_ros(write_yaml(tmp_path / "t.yaml", image="mask.png"))
    assert tri.free.tolist() == [[True, False, False, False, False, False]]


def test_ros_origin_yaw_is_ignored_with_a_warning(tmp_path):
    (tmp_path / "map.pgm").write_bytes(GOOD_PGM)
    # The ROS 1 and ROS 2 map_server test maps use origin [2.0, 3.0, 1.0].
    # 1e-7 is a number to ROS's YAML 1.2 reader (and here), a string to plain YAML 1.1.
    for yaw, shown in (("1.0", "1.0"), ("1e-7", "1e-07")):
        with pytest.warns(UserWarning, match=f"map.yaml line 3: the origin's yaw {shown} is "
                                             "ignored"):
            grid = read_ros(write_yaml(tmp_path / "map.yaml", origin=f"[2.0, 3.0, {yaw}]"))
        assert grid.origin == (2.0, 3.0) and grid.shape == (2, 4)


def test_ros_raw_mode(tmp_path):
    (tmp_path / "raw.pgm").write_bytes(b"P5 4 1 255\n" + bytes([0, 19, 100, 255]))
    g = read_ros(write_yaml(tmp_path / "raw.yaml", image="raw.pgm", mode="raw",
                            free_thresh=0.2))
    assert g.free.tolist() == [[True, True, False, False]]


def test_ros_colour_is_averaged(tmp_path):
    # Mean of (255, 255, 0) is 170: p = 0.33, between the thresholds, so unknown.
    Image.fromarray(np.array([[[255, 255, 0], [255, 255, 255]]], np.uint8)).save(
        tmp_path / "c.png")
    g = read_ros(write_yaml(tmp_path / "c.yaml", image="c.png"))
    assert g.free.tolist() == [[False, True]]


@pytest.mark.parametrize("grid", list(grids())[:2], ids=["13x21", "1x5"])
def test_png_round_trip(tmp_path, grid):
    placed = OccupancyGrid(grid.blocked, resolution=0.25, origin=(5.0, -1.0))
    path = write_image(placed, tmp_path / "g.png")
    back = read_image(path, resolution=0.25, origin=(5.0, -1.0))
    assert np.array_equal(back.blocked, placed.blocked)
    assert back.bounds == placed.bounds


def test_image_thresholds_negate_and_row_flip(tmp_path):
    # ROS occupancy p = 1 - v: 0 -> 1, 64 -> 0.75, 128 -> 0.50, 205 -> 0.196 (map_saver's
    # unknown grey), 230 -> 0.098, 255 -> 0.
    grey = np.array([[0, 64, 128, 205, 230, 255]], np.uint8)
    path = tmp_path / "ramp.png"
    Image.fromarray(np.vstack([grey, np.full((1, 6), 255, np.uint8)])).save(path)
    g = read_image(path, resolution=1.0)
    # The image's top row is the grid's last row (rows grow with y); unknown is blocked.
    assert g.blocked.tolist() == [[False] * 6, [True, True, True, True, False, False]]
    assert read_image(path, resolution=1.0, unknown="free").blocked[1].tolist() == [
        True, True, False, False, False, False]
    assert read_image(path, resolution=1.0, occupied_thresh=0.8, free_thresh=0.6).blocked[
        1].tolist() == [True, True, False, False, False, False]
    neg = read_image(path, resolution=1.0, negate=True)  # p = v
    assert neg.blocked[1].tolist() == [False, True, True, True, True, True]


def test_image_reads_unknown_like_ros(tmp_path):
    # The same pixels through from_image and from_ros give the same grid.
    rng = np.random.default_rng(3)
    pixels = rng.choice(np.array([0, 205, 254, 100, 180], np.uint8), size=(7, 9))
    (tmp_path / "map.pgm").write_bytes(b"P5 9 7 255\n" + pixels.tobytes())
    ros = read_ros(write_yaml(tmp_path / "map.yaml"))
    img = OccupancyGrid.from_image(tmp_path / "map.pgm", resolution=0.1, origin=(1.0, 2.0))
    assert np.array_equal(img.blocked, ros.blocked) and img.bounds == ros.bounds
    assert 0.4 < img.blocked.mean() < 1.0


def test_image_colour_and_16_bit(tmp_path):
    rgb = np.array([[[255, 0, 0], [0, 0, 255], [250, 250, 250]]], np.uint8)
    Image.fromarray(rgb).save(tmp_path / "rgb.png")
    assert read_image(tmp_path / "rgb.png", resolution=1).blocked.tolist() == [
        [True, True, False]]
    wide = np.array([[0, 30000, 60000, 65535]], np.uint16)  # p = 1, 0.54, 0.08, 0
    Image.fromarray(wide).save(tmp_path / "wide.png")
    assert read_image(tmp_path / "wide.png", resolution=1).blocked.tolist() == [
        [True, True, False, False]]


def test_broken_png_chunks_are_map_errors(tmp_path):
    # Pillow reports a broken chunk header as a SyntaxError; every mutation of the bytes
    # after the signature is a readable image or an InvalidMapError naming the file.
    path = tmp_path / "noise.png"
    Image.fromarray(np.random.default_rng(0).integers(0, 256, (32, 32), np.uint8)).save(path)
    good = path.read_bytes()
    broken = 0
    for pos in range(8, 60):
        for value in (0, 0x41, 0xFF):
            data = bytearray(good)
            data[pos] = value
            path.write_bytes(bytes(data))
            try:
                read_image(path, resolution=1.0)
            except InvalidMapError as exc:
                assert str(path) in str(exc)
                broken += 1
    assert broken > 0


@pytest.mark.parametrize("kw, match", [
    ({"resolution": 0}, "resolution"), ({"resolution": math.nan}, "resolution"),
    ({"resolution": 1, "occupied_thresh": 1.5}, "occupied_thresh"),
    ({"resolution": 1, "free_thresh": 0.9}, "free_thresh must be a number in"),
    ({"resolution": 1, "unknown": "grey"}, "unknown must be one of"),
    ({"resolution": 1, "origin": (1,)}, "origin"),
])
def test_image_bad_options(tmp_path, kw, match):
    path = write_image(OccupancyGrid(np.zeros((2, 2), bool)), tmp_path / "g.png")
    with pytest.raises(InvalidOptionError, match=match):
        read_image(path, **kw)


def test_writers_refuse_non_grids(tmp_path):
    for write in (write_movingai, write_ros, write_image):
        with pytest.raises(InvalidOptionError, match="OccupancyGrid"):
            write(np.zeros((2, 2), bool), tmp_path / "x.map")


def test_scenario_is_frozen():
    s = Scenario(2, "a.map", 4, 3, (0, 1), (3, 2), 3.5)
    assert s.goal_cell == (2, 3) and s.goal_point == (3.5, 2.5)
    with pytest.raises(AttributeError):
        s.bucket = 3


def test_scenarios_accept_spaces_and_version_1_0(tmp_path):
    path = tmp_path / "s.scen"
    path.write_text("version 1.0\n\n1 maps\\dao\\x.map 4 3 0 1 3 2 3.5\n  \n")
    [s] = read_scenarios(path)
    assert (s.bucket, s.map_name, s.start, s.goal) == (1, "x.map", (0, 1), (3, 2))


# -- malformed files --------------------------------------------------------------------------

MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"

BAD_MAPS = {
    "empty": (b"", 1, "type octile"),
    "binary": (b"\x89PNG\r\n\x1a\n\x00\x00", 1, "type octile"),
    "type": (MAP.replace("octile", "hex"), 1, "expected 'type octile'"),
    "height_key": (MAP.replace("height", "heigth"), 2, "expected 'height <rows>'"),
    "height_value": (MAP.replace("height 3", "height three"), 2, "whole number"),
    "negative": (MAP.replace("width 4", "width -4"), 3, "whole number"),
    "no_width": (MAP.replace("width 4\n", ""), 3, "expected 'width <columns>'"),
    "no_map": (MAP.replace("map\n", ""), 4, "expected 'map'"),
    "short_row": (MAP.replace(".@@.", ".@@"), 6, "expected 4 characters, got 3"),
    "long_row": (MAP.replace(".@@.", ".@@.."), 6, "expected 4 characters, got 5"),
    "few_rows": ("\n".join(MAP.split("\n")[:6]) + "\n", 7, "ends after 2 map rows"),
    "letter": (MAP.replace(".@@.", ".x@."), 6, "unknown terrain letter 'x' in column 2"),
    "tab": (MAP.replace(".@@.", ".@\t."), 6, "unknown terrain letter"),
    "extra": (MAP + "....\n", 8, "unexpected text after the 3 map rows"),
    "crlf_short": (MAP.replace("\n", "\r\n").replace(".@@.", ".@@"), 6, "got 3"),
    "header_cut": ("type octile\nheight 3\n", 3, "the end of the file"),
    # Without the type line the line numbers shift by one.
    "untyped_short_row": (MAP.split("\n", 1)[1].replace(".@@.", ".@@"), 5, "got 3"),
    "untyped_no_map": (MAP.split("\n", 1)[1].replace("map\n", ""), 3, "expected 'map'"),
}


@pytest.mark.parametrize("variant", ["no_type_line", "bom", "trailing_blanks", "all"])
def test_movingai_variants_other_tools_write(tmp_path, variant):
    text = MAP
    if variant in ("no_type_line", "all"):
        text = text.split("\n", 1)[1]
    if variant in ("trailing_blanks", "all"):
        text = text.replace("\n", " \t \n")
    data = text.encode()
    if variant in ("bom", "all"):
        data = b"\xef\xbb\xbf" + data
    path = tmp_path / "variant.map"
    path.write_bytes(data)
    grid = read_movingai(path)
    assert grid.blocked.astype(int).tolist() == [[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]]


def test_missing_files_are_map_errors(tmp_path):
    for read in (read_movingai, read_scenarios, read_ros,
                 lambda p: read_image(p, resolution=1.0)):
        with pytest.raises(InvalidMapError, match=re.escape(str(tmp_path / "nope.x"))):
            read(tmp_path / "nope.x")
    with pytest.raises(InvalidMapError, match="cannot read"):
        read_movingai(tmp_path)  # a folder


ROW = "0\tarena.map\t49\t49\t1\t11\t1\t12\t1"
BAD_SCENS = {
    "no_header": (f"{ROW}\n", 1, "'version 1' header is missing"),
    "version": (f"version 3\n{ROW}\n", 1, "expected the header 'version 1'"),
    "empty": ("", 1, "expected the header"),
    "fields": (f"version 1\n{ROW}\n0\tarena.map\t49\t49\t1\t11\t1\t12\n", 3,
               "expected 9 fields"),
    "start_x": ("version 1\n" + ROW.replace("\t1\t11", "\tone\t11") + "\n", 2,
                "field 5 (start x) must be a whole number, got 'one'"),
    "float_cell": ("version 1\n" + ROW.replace("\t1\t11", "\t1.5\t11") + "\n", 2,
                   "field 5 (start x)"),
    "length": ("version 1\n" + ROW[:-1] + "x1\n", 2, "field 9 (optimal length)"),
    "negative": ("version 1\n" + ROW[:-1] + "-1\n", 2, "field 9 (optimal length)"),
    "nan": ("version 1\n" + ROW[:-1] + "nan\n", 2, "finite number"),
    "outside": ("version 1\n" + ROW.replace("\t1\t12\t", "\t49\t12\t") + "\n", 2,
                "goal (49, 12) lies outside the map of width 49"),
    "size": ("version 1\n" + ROW.replace("49\t49", "0\t49") + "\n", 2, "must be positive"),
    "utf8": (b"version 1\n" + ROW.encode() + b"\n\xff\xfe\n", 3, "not UTF-8"),
}


MALFORMED = [(read_movingai, ".map", case, *BAD_MAPS[case]) for case in BAD_MAPS] + [
    (read_scenarios, ".scen", case, *BAD_SCENS[case]) for case in BAD_SCENS]


@pytest.mark.parametrize(("read", "suffix", "case", "content", "line", "what"), MALFORMED,
                         ids=[f"{suffix}-{case}" for _, suffix, case, *_ in MALFORMED])
def test_malformed_file_names_file_and_line(tmp_path, read, suffix, case, content, line, what):
    path = tmp_path / f"{case}{suffix}"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(InvalidMapError) as exc:
        read(path)
    msg = str(exc.value)
    assert f"{case}{suffix} line {line}:" in msg and what in msg, msg


GOOD_PGM = b"P5\n4 2\n255\n" + PIXELS.tobytes()
BAD_ROS = {
    # case: (yaml overrides, pgm bytes, file named in the message, line or None, text)
    "missing_key": ({"free_thresh": None}, GOOD_PGM, "map.yaml", None,
                    "missing key(s) free_thresh"),
    "origin_short": ({"origin": "[1.0, 2.0]"}, GOOD_PGM, "map.yaml", 3, "[x, y, yaw]"),
    "resolution": ({"resolution": -0.1}, GOOD_PGM, "map.yaml", 2, "resolution must be > 0"),
    "resolution_text": ({"resolution": "fine"}, GOOD_PGM, "map.yaml", 2, "finite number"),
    "negate": ({"negate": 2}, GOOD_PGM, "map.yaml", 4, "negate must be 0 or 1"),
    "thresholds": ({"free_thresh": 0.9}, GOOD_PGM, "map.yaml", 6, "free_thresh must be in"),
    "occupied": ({"occupied_thresh": 1.5}, GOOD_PGM, "map.yaml", 5, "occupied_thresh"),
    "mode": ({"mode": "binary"}, GOOD_PGM, "map.yaml", 7, "mode must be one of 'trinary'"),
    "image_type": ({"image": "[1, 2]"}, GOOD_PGM, "map.yaml", 1, "image must be"),
    "no_image": ({"image": "other.pgm"}, GOOD_PGM, "map.yaml", 1, "cannot read the image"),
    "pgm_truncated": ({}, GOOD_PGM[:-3], "map.pgm", None, "holds 5 bytes, expected 8"),
    "pgm_header": ({}, b"P5\n4 x2\n255\n" + PIXELS.tobytes(), "map.pgm", 2,
                   "expected the PGM height"),
    "pgm_comment_line": ({}, b"P5\n#c\n#c\n4\n\n2 0\n", "map.pgm", 6,
                         "maximum grey value must be 1..65535"),
    "pgm_short_header": ({}, b"P5\n4 2\n", "map.pgm", 3, "ends before the maximum"),
    "pgm_above_max": ({}, b"P5 4 2 100\n" + PIXELS.tobytes(), "map.pgm", None,
                      "above the maximum 100"),
    "p2_token": ({}, b"P2\n4 2\n255\n0 1 2 3\n4 five 6 7\n", "map.pgm", 5,
                 "grey value 'five'"),
    "p2_above_max": ({}, b"P2\n2 1\n9\n\n3 10\n", "map.pgm", 5, "grey value '10'"),
    "p2_truncated": ({}, b"P2\n4 2\n255\n0 1 2\n", "map.pgm", 4, "holds 3 grey values"),
    "not_image": ({}, b"this is no image", "map.pgm", None, "cannot read the image"),
}


@pytest.mark.parametrize("case", BAD_ROS)
def test_malformed_ros_maps_name_file_and_line(tmp_path, case):
    over, pgm, named, line, what = BAD_ROS[case]
    (tmp_path / "map.pgm").write_bytes(pgm)
    yaml_path = write_yaml(tmp_path / "map.yaml", **over)
    with pytest.raises(InvalidMapError) as exc:
        read_ros(yaml_path)
    msg = str(exc.value)
    where = f"{named} line {line}:" if line is not None else f"{named}"
    assert where in msg and what in msg, msg


@pytest.mark.parametrize("text, line", [("image: [a\nresolution: 1\n", 2),
                                        ("- a\n- b\n", 1),
                                        ("resolution: 1\nresolution: : 2\n", 2)])
def test_bad_yaml_names_the_line(tmp_path, text, line):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InvalidMapError, match=re.escape(f"bad.yaml line {line}:")):
        read_ros(path)



@pytest.mark.parametrize("passable", [5, None, [".", 3], ["ab"]])
def test_passable_must_be_terrain_letters(tmp_path, passable):
    path = tmp_path / "m.map"
    path.write_text(MAP)
    with pytest.raises(InvalidOptionError, match="passable must be a string of terrain"):
        read_movingai(path, passable=passable)
