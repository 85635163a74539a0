"""The layout validator (networks/layout.py) and the network builder (networks/build.py).

Every invalid layout must be refused with a LayoutError whose message is one line naming
the offending field; valid layouts must build into a SUMO network sumolib can read.
"""
from __future__ import annotations

import subprocess
import sys
import uuid
from pathlib import Path

import pytest
import sumolib
import yaml

from networks.build import BUILT_DIR, JUNCTION_RADIUS, build_network
from networks.layout import (
    LAYOUT_DIR, LayoutError, bundled_layouts, edge_id, load_layout, resolve_layout_path,
)

REPO = Path(__file__).resolve().parent.parent
BUNDLED = ("paper", "large", "tiny")


# ---------------------------------------------------------------- helpers

def bundled_data(name: str) -> dict:
    return yaml.safe_load((LAYOUT_DIR / f"{name}.yaml").read_text())


def write_layout(folder: Path, data, filename: str = "layout.yaml") -> Path:
    path = folder / filename
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def assert_one_line(message: str) -> None:
    assert message.strip(), "empty error message"
    assert "\n" not in message and "\r" not in message, f"message spans lines: {message!r}"
    assert len(message.splitlines()) == 1, f"message spans lines: {message!r}"


def assert_refused(path, *mentions: str) -> str:
    """load_layout(path) raises a one-line LayoutError mentioning every string given."""
    with pytest.raises(LayoutError) as info:
        load_layout(path)
    message = str(info.value)
    assert_one_line(message)
    for text in mentions:
        assert text in message, f"{text!r} not in error message {message!r}"
    return message


def setter(dotted: str, value):
    """A mutation that sets data[a][b]... = value for the dotted path 'a.b...'."""
    def mutate(data):
        *parents, last = dotted.split(".")
        cur = data
        for key in parents:
            cur = cur.setdefault(key, {})
        cur[last] = value
    return mutate


def deleter(dotted: str):
    def mutate(data):
        *parents, last = dotted.split(".")
        cur = data
        for key in parents:
            cur = cur[key]
        del cur[last]
    return mutate


# ---------------------------------------------------------------- valid layouts

def test_bundled_names_are_listed():
    assert set(BUNDLED) <= set(bundled_layouts())


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_layout_loads(name):
    data = bundled_data(name)
    lay = load_layout(name)
    assert lay.name == name
    assert (lay.columns, lay.rows) == (data["grid"]["columns"], data["grid"]["rows"])
    assert lay.spacing == float(data["grid"]["spacing"])
    assert set(lay.pickups) == set(data["pickups"])
    assert set(lay.dropoffs) == set(data["dropoffs"])
    assert set(lay.robots) == set(data["robots"])
    assert set(lay.obstacles) == set(data.get("obstacles") or {})
    assert lay.pickups == {k: tuple(map(tuple, a)) for k, a in data["pickups"].items()}
    assert lay.digest and lay.source == str(LAYOUT_DIR / f"{name}.yaml")
    # By name and by path give the same layout.
    assert load_layout(LAYOUT_DIR / f"{name}.yaml") == lay


def test_grid_aisles_count_and_removed():
    lay = load_layout("tiny")
    # 3 x 3 grid: 2 horizontal aisles per row * 3 rows + the same vertically.
    assert len(lay.aisles()) == 12
    assert lay.blocked() == {((1, 1), (2, 1))}


@pytest.mark.parametrize("name", ["tiny", "paper"])
def test_build_network(tmp_path, name):
    built = build_network(name, out_dir=tmp_path)
    lay = built.layout
    for f in (built.net_file, built.additional_file, built.config_file):
        assert f.is_file() and f.stat().st_size > 0, f
        assert f.parent == tmp_path
    assert built.net_file.name == f"{name}.net.xml"
    assert built.additional_file.name == f"{name}.add.xml"
    assert built.config_file.name == f"{name}.sumocfg"
    # Nothing half-written is left behind (the build folder is temporary).
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        f"{name}.{ext}" for ext in ("net.xml", "add.xml", "sumocfg", "stamp"))

    net = sumolib.net.readNet(str(built.net_file))
    assert len(net.getNodes()) == lay.columns * lay.rows
    edges = {e.getID(): e for e in net.getEdges()}
    expected = {edge_id((a, b)) for a, b in lay.aisles()} | {edge_id((b, a)) for a, b in lay.aisles()}
    assert set(edges) == expected
    # The junctions take only the width of the crossing aisles (plus the small corner
    # radius), so each aisle edge keeps most of the spacing between junctions.
    junction_half = lay.lanes * lay.lane_width + JUNCTION_RADIUS
    for e in edges.values():
        assert e.getLaneNumber() == lay.lanes
        assert e.getLength() >= lay.spacing - 2 * junction_half - 1e-6, (e.getID(), e.getLength())
        assert e.getLength() <= lay.spacing
    if name == "paper":
        assert min(e.getLength() for e in edges.values()) >= 0.75 * lay.spacing

    add = built.additional_file.read_text()
    for station in (*lay.pickups, *lay.dropoffs):
        assert f'<containerStop id="{station}"' in add
    for obstacle in lay.obstacles:
        assert f'<poi id="{obstacle}"' in add
    cfg = built.config_file.read_text()
    assert f'"{name}.net.xml"' in cfg and f'"{name}.add.xml"' in cfg


def test_build_is_cached_and_follows_the_layout(tmp_path):
    """A variant of tiny: removed aisles vanish from the net, zones set the speed."""
    data = bundled_data("tiny")
    data["name"] = "tiny_variant"
    data["aisles"]["removed"] = [[[2, 1], [2, 2]]]
    data["zones"] = {"slow": {"from": [0, 0], "to": [0, 2], "speed": 0.5}}
    path = write_layout(tmp_path, data, "variant.yaml")
    out = tmp_path / "out"
    built = build_network(path, out_dir=out)
    net = sumolib.net.readNet(str(built.net_file))
    assert not net.hasEdge("x2y1-x2y2") and not net.hasEdge("x2y2-x2y1")
    assert len(net.getEdges()) == 2 * 11
    assert net.getEdge("x0y0-x0y1").getSpeed() == pytest.approx(0.5)
    assert net.getEdge("x0y2-x1y2").getSpeed() == pytest.approx(1.0)

    mtime = built.net_file.stat().st_mtime_ns
    again = build_network(path, out_dir=out)
    assert again.net_file == built.net_file
    assert built.net_file.stat().st_mtime_ns == mtime, "unchanged layout was rebuilt"


def test_build_refuses_invalid_layout_and_writes_nothing(tmp_path):
    data = bundled_data("tiny")
    data["pickups"]["K1"] = [[1, 1], [2, 1]]  # on the obstacle's aisle
    path = write_layout(tmp_path, data)
    out = tmp_path / "out"
    with pytest.raises(LayoutError) as info:
        build_network(path, out_dir=out)
    assert_one_line(str(info.value))
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("first, second", [
    pytest.param([[0, 0], [0, 1]], [[0, 1], [0, 0]], id="up-then-down"),
    pytest.param([[0, 1], [0, 0]], [[0, 0], [0, 1]], id="down-then-up"),
])
def test_opposite_directions_of_one_aisle_are_separate_places(tmp_path, first, second):
    """Stations and starts take one direction of an aisle; the order they are listed in
    must not change whether the other direction is free."""
    data = bundled_data("tiny")
    data["robots"] = {"A": first, "B": second}
    lay = load_layout(write_layout(tmp_path, data))
    assert set(lay.robots) == {"A", "B"}


# ---------------------------------------------------------------- invalid layouts

def _cut_off_pickup(kind: str):
    """Cut K1's aisle [[1, 2], [2, 2]] off from the rest of the floor, by removing aisles
    or by putting obstacles on them; robot B moves off an aisle that is cut."""
    cut = [[[0, 2], [1, 2]], [[1, 1], [1, 2]], [[2, 1], [2, 2]]]

    def mutate(data):
        data["robots"]["B"] = [[0, 1], [0, 2]]
        if kind == "removed":
            data.setdefault("aisles", {})["removed"] = cut
        else:
            data["obstacles"] = {f"Z{i + 1}": a for i, a in enumerate(cut)}
    return mutate


def _cut_off_dropoff(data):
    """M1's aisle [[2, 0], [1, 0]] with no way in."""
    data.setdefault("aisles", {})["removed"] = [[[0, 0], [1, 0]], [[1, 0], [1, 1]], [[2, 0], [2, 1]]]


TEXT_CASES = [
    pytest.param("grid: {columns: 3, rows: 3\npickups: {}\n", ("not valid YAML", "line "),
                 id="yaml-unclosed-brace"),
    pytest.param("grid:\n  columns: 3\n rows: 3\n", ("not valid YAML", "line 3"),
                 id="yaml-bad-indent"),
    pytest.param("grid:\n\tcolumns: 3\n", ("not valid YAML", "line 2"), id="yaml-tab"),
    pytest.param("- grid\n- pickups\n", ("(top level)", "mapping", "list"), id="top-level-list"),
    pytest.param("just some text\n", ("(top level)", "mapping", "str"), id="top-level-scalar"),
    pytest.param("", ("(top level)", "mapping"), id="empty-file"),
]


@pytest.mark.parametrize("text, mentions", TEXT_CASES)
def test_unparsable_or_not_a_mapping(tmp_path, text, mentions):
    path = tmp_path / "layout.yaml"
    path.write_text(text)
    assert_refused(path, str(path), *mentions)


def test_not_utf8(tmp_path):
    path = tmp_path / "layout.yaml"
    path.write_bytes(b"name: caf\xe9\n")
    assert_refused(path, str(path), "UTF-8")


INVALID = [
    # keys
    pytest.param(setter("colour", "red"), ("colour", "unknown key"), id="unknown-top-level-key"),
    pytest.param(setter("grid.colums", 3), ("grid", "colums", "unknown key"), id="unknown-key-grid.colums"),
    pytest.param(setter("stations.loadtime", 3), ("stations", "loadtime"), id="unknown-key-stations"),
    pytest.param(setter("robot.speed", 1.0), ("robot", "'speed'"), id="unknown-key-robot"),
    pytest.param(deleter("pickups"), ("missing required key", "pickups"), id="missing-pickups"),
    pytest.param(deleter("robots"), ("missing required key", "robots"), id="missing-robots"),
    pytest.param(deleter("grid.rows"), ("grid", "missing required key", "rows"), id="missing-grid.rows"),
    pytest.param(setter("extra_starts", {}), ("extra_starts", "spacing"), id="missing-extra_starts.spacing"),
    # types
    pytest.param(setter("grid.columns", "eleven"), ("grid.columns", "whole number", "eleven"),
                 id="grid.columns-text"),
    pytest.param(setter("grid.spacing", True), ("grid.spacing", "number"), id="grid.spacing-bool"),
    pytest.param(setter("aisles.lanes", 2.5), ("aisles.lanes", "whole number", "2.5"), id="aisles.lanes-float"),
    pytest.param(setter("grid.rows", True), ("grid.rows", "whole number"), id="grid.rows-bool"),
    pytest.param(setter("grid.spacing", float("nan")), ("grid.spacing", "finite"), id="grid.spacing-nan"),
    pytest.param(setter("aisles.speed", float("inf")), ("aisles.speed", "finite"), id="aisles.speed-inf"),
    pytest.param(setter("grid.spacing", 10 ** 400), ("grid.spacing", "finite"), id="grid.spacing-huge-int"),
    pytest.param(setter("grid", [3, 3]), ("grid", "mapping", "list"), id="grid-a-list"),
    pytest.param(setter("pickups", [[[1, 2], [2, 2]]]), ("pickups", "mapping", "list"), id="pickups-a-list"),
    pytest.param(setter("aisles.removed", 5), ("aisles.removed", "list"), id="aisles.removed-not-list"),
    pytest.param(setter("name", "my floor"), ("name", "my floor"), id="name-with-space"),
    pytest.param(setter("description", 5), ("description", "text"), id="description-number"),
    # ranges
    pytest.param(setter("grid.rows", 0), ("grid.rows", "at least 2"), id="grid.rows-zero"),
    pytest.param(setter("grid.columns", 10**9), ("grid.columns", "at most 200"), id="grid.columns-huge"),
    pytest.param(setter("grid.columns", -3), ("grid.columns", "at least 2"), id="grid.columns-negative"),
    pytest.param(setter("aisles.lanes", 0), ("aisles.lanes", "at least 1"), id="aisles.lanes-zero"),
    pytest.param(setter("aisles.lanes", 5), ("aisles.lanes", "at most 4"), id="aisles.lanes-too-many"),
    pytest.param(setter("stations.load_time", -1), ("stations.load_time", "at least 0"),
                 id="stations.load_time-negative"),
    pytest.param(setter("grid.spacing", 2), ("grid.spacing", "at least 5"), id="grid.spacing-too-small"),
    pytest.param(setter("robot.max_speed", 0.1), ("robot.max_speed", "0.2"), id="robot.max_speed-too-slow"),
    pytest.param(setter("stations.length", 12.0), ("stations.length", "grid.spacing"), id="station-too-long"),
    # nodes and aisles
    pytest.param(setter("pickups.K1", [[5, 0], [2, 2]]), ("pickups.K1", "[5, 0]", "off the grid"),
                 id="node-off-grid"),
    pytest.param(setter("robots.A", [[0, -1], [0, 0]]), ("robots.A", "off the grid"), id="node-negative"),
    pytest.param(setter("dropoffs.M1", [[0, 0], [2, 0]]), ("dropoffs.M1", "not neighbours"),
                 id="aisle-nodes-two-apart"),
    pytest.param(setter("pickups.K1", [[1, 1], [2, 2]]), ("pickups.K1", "not neighbours"),
                 id="aisle-nodes-diagonal"),
    pytest.param(setter("pickups.K1", [[1, 1], [1, 1]]), ("pickups.K1", "not neighbours"),
                 id="aisle-nodes-same"),
    pytest.param(setter("pickups.K1", [[1], [2, 2]]), ("pickups.K1", "[column, row]", "[1]"),
                 id="node-one-number"),
    pytest.param(setter("pickups.K1", [["a", 2], [2, 2]]), ("pickups.K1", "[column, row]"),
                 id="node-text"),
    pytest.param(setter("pickups.K1", [[1.0, 2], [2, 2]]), ("pickups.K1", "[column, row]"),
                 id="node-float"),
    pytest.param(setter("pickups.K1", [[1, 2], [2, 2], [2, 1]]), ("pickups.K1", "[[c1, r1], [c2, r2]]"),
                 id="aisle-three-nodes"),
    pytest.param(setter("pickups.K1", "north"), ("pickups.K1", "[[c1, r1], [c2, r2]]"), id="aisle-text"),
    pytest.param(setter("aisles.removed", [[1, 2]]), ("aisles.removed[0]",), id="removed-entry-a-node"),
    pytest.param(setter("zones", {"slow": {"from": [0, 0], "to": [9, 9], "speed": 0.5}}),
                 ("zones.slow.to", "off the grid"), id="zone-corner-off-grid"),
    # features on top of each other
    pytest.param(setter("pickups.K1", [[1, 1], [2, 1]]), ("pickups.K1", "obstacles.Z1", "already taken"),
                 id="pickup-on-obstacle-aisle"),
    pytest.param(setter("pickups.K1", [[2, 1], [1, 1]]), ("pickups.K1", "obstacles.Z1", "already taken"),
                 id="pickup-on-obstacle-aisle-reversed"),
    pytest.param(setter("robots.B", [[0, 0], [0, 1]]), ("robots.B", "robots.A", "already taken"),
                 id="two-robots-one-aisle"),
    pytest.param(setter("robots.B", [[1, 2], [2, 2]]), ("robots.B", "pickups.K1", "already taken"),
                 id="robot-on-pickup"),
    pytest.param(setter("dropoffs.M1", [[1, 2], [2, 2]]), ("dropoffs.M1", "pickups.K1", "already taken"),
                 id="dropoff-on-pickup"),
    pytest.param(setter("obstacles.Z2", [[2, 1], [1, 1]]), ("obstacles.Z2", "obstacles.Z1", "already taken"),
                 id="two-obstacles-one-aisle"),
    # removed aisles and reachability
    pytest.param(setter("aisles.removed", [[[2, 2], [1, 2]]]), ("pickups.K1", "aisles.removed"),
                 id="pickup-on-removed-aisle"),
    pytest.param(setter("aisles.removed", [[[1, 1], [2, 1]]]), ("obstacles.Z1", "aisles.removed"),
                 id="obstacle-on-removed-aisle"),
    pytest.param(_cut_off_pickup("removed"), ("pickups.K1", "unreachable", "aisles.removed"),
                 id="pickup-cut-off-by-removed"),
    pytest.param(_cut_off_dropoff, ("dropoffs.M1", "unreachable", "pickups.K1"),
                 id="dropoff-cut-off-by-removed"),
    pytest.param(_cut_off_pickup("obstacles"), ("obstacles:", "obstacles cut every path", "pickups.K1"),
                 id="pickup-cut-off-by-obstacles"),
    # junctions without turning round
    pytest.param(setter("aisles.no_turnarounds", "none"), ("aisles.no_turnarounds", '"all"', '"stations"', "list"),
                 id="no_turnarounds-text"),
    pytest.param(setter("aisles.no_turnarounds", 5), ("aisles.no_turnarounds", '"all"'), id="no_turnarounds-number"),
    pytest.param(setter("aisles.no_turnarounds", [[3, 0]]), ("aisles.no_turnarounds[0]", "off the grid"),
                 id="no_turnarounds-off-grid"),
    pytest.param(setter("aisles.no_turnarounds", [1, 1]), ("aisles.no_turnarounds[0]", "[column, row]"),
                 id="no_turnarounds-a-bare-node"),
    pytest.param(lambda d: d["aisles"].update(removed=[[[2, 0], [2, 1]]], no_turnarounds=[[2, 0]]),
                 ("aisles.no_turnarounds[0]", "[2, 0]", "dead end"), id="no_turnarounds-at-a-dead-end"),
    pytest.param(lambda d: d["aisles"].update(removed=[[[2, 0], [2, 1]]], no_turnarounds=[[[1, 0], [2, 0]]]),
                 ("aisles.no_turnarounds[0]", "[2, 0]", "dead end"), id="no_turnarounds-aisle-into-a-dead-end"),
    pytest.param(lambda d: d["aisles"].update(removed=[[[0, 1], [1, 1]]], no_turnarounds=[[[0, 1], [1, 1]]]),
                 ("aisles.no_turnarounds[0]", "aisles.removed"), id="no_turnarounds-removed-aisle"),
    pytest.param(setter("aisles.no_turnarounds", [[[0, 0], [2, 0]]]), ("aisles.no_turnarounds[0]", "not neighbours"),
                 id="no_turnarounds-aisle-not-neighbours"),
    # empty required collections
    pytest.param(setter("pickups", {}), ("pickups", "at least 1"), id="pickups-empty"),
    pytest.param(setter("pickups", None), ("pickups", "at least 1"), id="pickups-null"),
    pytest.param(setter("dropoffs", {}), ("dropoffs", "at least 1"), id="dropoffs-empty"),
    # zones
    pytest.param(setter("zones", {"slow": {"from": [0, 0], "to": [1, 1], "speed": 0}}),
                 ("zones.slow.speed", "at least 0.2"), id="zone-speed-zero"),
    pytest.param(setter("zones", {"slow": {"from": [0, 0], "to": [1, 1], "speed": "fast"}}),
                 ("zones.slow.speed", "number"), id="zone-speed-text"),
    pytest.param(setter("zones", {"slow": {"from": [0, 0], "to": [1, 1], "speed": 9}}),
                 ("zones.slow.speed", "at most 5"), id="zone-speed-too-fast"),
    pytest.param(setter("zones", {"slow": {"from": [0, 0], "to": [1, 1]}}),
                 ("zones.slow", "missing required key", "speed"), id="zone-speed-missing"),
    pytest.param(setter("zones", {"slow": 3}), ("zones.slow", "mapping"), id="zone-not-mapping"),
    # names that would break the one-line promise
    pytest.param(setter("pickups", {"K\n1": [[1, 1], [2, 1]]}),
                 ("pickups.K\\n1", "obstacles.Z1", "already taken"), id="feature-name-with-newline"),
]


@pytest.mark.parametrize("mutate, mentions", INVALID)
def test_invalid_layout_is_refused(tmp_path, mutate, mentions):
    data = bundled_data("tiny")
    mutate(data)
    path = write_layout(tmp_path, data)
    assert_refused(path, str(path), *mentions)


def test_invalid_paper_variant_is_refused(tmp_path):
    """The paper floor: a pick-up walled in by obstacles on all four sides of its entry."""
    data = bundled_data("paper")
    # K1 is entered from [4, 8]; block the other three aisles at that node.
    data["obstacles"].update({"Z6": [[3, 8], [4, 8]], "Z7": [[4, 7], [4, 8]], "Z8": [[4, 8], [4, 9]],
                              "Z9": [[5, 8], [6, 8]], "Z10": [[5, 7], [5, 8]], "Z11": [[5, 8], [5, 9]]})
    path = write_layout(tmp_path, data)
    assert_refused(path, "obstacles:", "obstacles cut every path", "pickups.K1")


def test_original_tiny_is_valid_after_round_trip(tmp_path):
    """The mutations above start from a valid layout: the unmodified dump loads."""
    lay = load_layout(write_layout(tmp_path, bundled_data("tiny")))
    assert lay.name == "tiny"


@pytest.mark.parametrize("target, mentions", [
    pytest.param("nosuch", ("'nosuch'", "large", "paper", "tiny"), id="unknown-bundled-name"),
    pytest.param("missing.yaml", ("missing.yaml", "does not exist"), id="missing-file"),
    pytest.param("missing.yml", ("missing.yml", "does not exist"), id="missing-file-yml"),
])
def test_missing_layout(tmp_path, target, mentions):
    if target.endswith((".yaml", ".yml")):
        target = str(tmp_path / target)
    for call in (resolve_layout_path, load_layout):
        with pytest.raises(LayoutError) as info:
            call(target)
        assert_one_line(str(info.value))
        for text in mentions:
            assert text in str(info.value)


# ---------------------------------------------------------------- command line

def _run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "networks.build", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=120)


def _leftovers(name: str) -> list[Path]:
    return sorted(BUILT_DIR.glob(f"{name}.*")) + sorted(BUILT_DIR.glob(f".{name}-*"))


@pytest.mark.parametrize("kind", ["feature-on-obstacle", "wrong-type", "unreachable",
                                  "yaml-syntax", "not-utf8"])
def test_cli_refuses_invalid_layout(tmp_path, kind):
    name = f"test_layout_bad_{uuid.uuid4().hex[:12]}"
    data = bundled_data("tiny")
    data["name"] = name
    path = tmp_path / f"{name}.yaml"
    if kind == "yaml-syntax":
        path.write_text(f"name: {name}\ngrid: {{columns: 3, rows: 3\n")
    elif kind == "not-utf8":
        path.write_bytes(f"name: {name}\ndescription: caf".encode() + b"\xe9\n")
    else:
        if kind == "feature-on-obstacle":
            data["pickups"]["K1"] = [[1, 1], [2, 1]]
        elif kind == "wrong-type":
            data["grid"]["columns"] = "eleven"
        else:
            _cut_off_pickup("removed")(data)
        write_layout(tmp_path, data, path.name)

    proc = _run_cli(str(path))
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: "), lines[0]
    assert str(path) in lines[0]
    assert proc.stdout == ""
    assert _leftovers(name) == []


@pytest.mark.parametrize("target", ["nosuch_layout_for_tests", "/nonexistent/dir/floor.yaml"])
def test_cli_missing_layout(target):
    proc = _run_cli(target)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert _leftovers("nosuch_layout_for_tests") == []


def test_valid_layout_with_unique_name_builds(tmp_path):
    """The valid counterpart of the CLI cases (the CLI writes only to networks/built, so
    this builds through build_network into tmp_path)."""
    name = f"test_layout_ok_{uuid.uuid4().hex[:12]}"
    data = bundled_data("tiny")
    data["name"] = name
    path = write_layout(tmp_path, data, f"{name}.yaml")
    built = build_network(path, out_dir=tmp_path / "out")
    assert built.layout.name == name
    assert built.net_file == tmp_path / "out" / f"{name}.net.xml"
    net = sumolib.net.readNet(str(built.net_file))
    assert len(net.getNodes()) == 9
    assert _leftovers(name) == []


# ---------------------------------------------------------------- junctions without turning round

def _turns(net) -> set[tuple[str, str]]:
    """Every (aisle in, aisle out) a junction of a built network connects."""
    return {(e.getID(), f.getID()) for e in net.getEdges() for f in e.getOutgoing()}


def _turn_rounds(net) -> set[str]:
    """The junctions of a built network where some aisle leads back along itself."""
    return {e.getToNode().getID() for e in net.getEdges() for f in e.getOutgoing()
            if f.getToNode() == e.getFromNode()}


def test_turn_rounds_everywhere_by_default_and_nowhere_listed(tmp_path):
    """Bundled floors turn round at every junction; aisles.no_turnarounds takes exactly the
    listed junctions' turn rounds away (every other turn stays), and "all" every one but
    a dead end's."""
    paper = sumolib.net.readNet(str(build_network("paper", out_dir=tmp_path / "paper").net_file))
    assert _turn_rounds(paper) == {n.getID() for n in paper.getNodes()}
    data = bundled_data("paper")
    data["name"], data["aisles"]["no_turnarounds"] = "paper-k1", [[4, 8], [5, 8]]
    built = build_network(write_layout(tmp_path, data, "k1.yaml"), out_dir=tmp_path / "k1")
    assert {at for _, at in built.layout.no_turnarounds} == {(4, 8), (5, 8)} and len(built.layout.no_turnarounds) == 8
    net = sumolib.net.readNet(str(built.net_file))
    assert _turn_rounds(net) == _turn_rounds(paper) - {"x4y8", "x5y8"}
    gone = _turns(paper) - _turns(net)   # only the turn rounds at those two junctions
    assert _turns(net) <= _turns(paper) and len(gone) == 8
    assert all(a.split("-")[1] in ("x4y8", "x5y8") and a.split("-")[::-1] == b.split("-") for a, b in gone)
    tiny = bundled_data("tiny")
    tiny["name"] = "tiny-bay"
    tiny["aisles"].update(removed=[[[0, 0], [1, 0]]], no_turnarounds="all")
    built = build_network(write_layout(tmp_path, tiny, "bay.yaml"), out_dir=tmp_path / "bay")
    assert _turn_rounds(sumolib.net.readNet(str(built.net_file))) == {"x0y0"}   # the dead end keeps its own
    assert {at for _, at in built.layout.no_turnarounds} == {(c, r) for c in range(3) for r in range(3)} - {(0, 0)}


def test_no_turning_round_after_one_aisle_or_out_of_every_station(tmp_path):
    """An aisle listed takes only the turn round at its end for robots that drove it;
    "stations" takes the turn round at the end of each station's aisle, on the way out."""
    paper = sumolib.net.readNet(str(build_network("paper", out_dir=tmp_path / "paper").net_file))
    data = bundled_data("paper")
    data["name"], data["aisles"]["no_turnarounds"] = "paper-k1-out", [[[4, 8], [5, 8]]]
    net = sumolib.net.readNet(str(build_network(write_layout(tmp_path, data, "out.yaml"), out_dir=tmp_path / "out").net_file))
    assert _turns(paper) - _turns(net) == {("x4y8-x5y8", "x5y8-x4y8")}
    data["name"], data["aisles"]["no_turnarounds"] = "paper-stations", "stations"
    built = build_network(write_layout(tmp_path, data, "stations.yaml"), out_dir=tmp_path / "stations")
    assert set(built.layout.no_turnarounds) == {*built.layout.pickups.values(), *built.layout.dropoffs.values()}
    assert _turns(paper) - _turns(sumolib.net.readNet(str(built.net_file))) == {
        ("x4y8-x5y8", "x5y8-x4y8"), ("x2y4-x2y5", "x2y5-x2y4"), ("x8y5-x8y4", "x8y4-x8y5"), ("x6y1-x7y1", "x7y1-x6y1")}


def test_no_turnarounds_that_trap_robots_are_refused(tmp_path):
    """A ring of four aisles without turning round: robots driving one way round never
    reach the other; a ladder of two squares is fine until an obstacle on its middle rung
    leaves such a ring, on which K1's robots drive round the wrong way for M."""
    ring = {"name": "ring", "grid": {"columns": 2, "rows": 2, "spacing": 28.0}, "aisles": {"no_turnarounds": "all"},
            "pickups": {"K": [[0, 0], [1, 0]]}, "dropoffs": {"M": [[1, 1], [0, 1]]}, "robots": {"A": [[0, 1], [0, 0]]}}
    assert_refused(write_layout(tmp_path, ring, "ring.yaml"), "aisles.no_turnarounds", "never reach",
                   "without turning round")
    ladder = dict(ring, name="ladder", grid={"columns": 3, "rows": 2, "spacing": 28.0},
                  dropoffs={"M": [[0, 1], [1, 1]]})
    assert len(load_layout(write_layout(tmp_path, ladder, "ladder.yaml")).no_turnarounds) == 14   # 7 aisles, both ways
    ladder["obstacles"] = {"Z": [[1, 0], [1, 1]]}
    assert_refused(write_layout(tmp_path, ladder, "ladder.yaml"), "obstacles:", "no_turnarounds",
                   "cut every path")
    ladder["aisles"] = {"no_turnarounds": [[0, 0]]}   # turning round allowed elsewhere: fine again
    load_layout(write_layout(tmp_path, ladder, "ladder.yaml"))
    tiny = bundled_data("tiny")   # an aisle removed beside the obstacle: K1's way on ends there
    tiny["aisles"].update(removed=[[[2, 0], [2, 1]]], no_turnarounds="all")
    assert_refused(write_layout(tmp_path, tiny, "tiny.yaml"), "obstacles:", "pickups.K1", "dropoffs.M1")


def test_robots_never_turn_round_where_the_layout_forbids_it(tmp_path, make_env):
    """On paper without turning round at K1's two junctions the routes and the compass
    route actions have no way back along the aisle there (elsewhere they do), and tracking
    under the shield still delivers every robot, none of them crossing x4y8 or x5y8 back
    along the aisle it came by."""
    from agents.controllers.rules import TrackingController

    data = bundled_data("paper")
    data["name"], data["aisles"]["no_turnarounds"] = "paper-k1", [[4, 8], [5, 8]]
    env = make_env(layout=str(write_layout(tmp_path, data, "k1.yaml")), num_robots=12, safety="shield", seed=0)
    fl = env.floor
    back = {e: fl.reverse[e][0] for e in range(len(fl.edge_ids))}
    for eid in ("x5y8-x4y8", "x3y8-x4y8", "x4y8-x5y8", "x6y8-x5y8"):
        assert back[fl.index[eid]] not in fl.out[fl.index[eid]]
    assert back[fl.index["x3y7-x3y8"]] in fl.out[fl.index["x3y7-x3y8"]]
    obs, _ = env.reset(seed=5)
    last = {}   # each robot's last aisle
    turned_round = []
    while env.agents:
        obs, *_ = env.step(TrackingController().act(obs))
        for a in env.agents:
            i = env.agent_index[a]
            if env._state["internal"][i]:
                continue
            e = int(env._state["edge"][i])
            if a in last and last[a] != e and back[last[a]] == e:
                turned_round.append((a, fl.edge_ids[last[a]], fl.edge_ids[e]))
            last[a] = e
    records = env.episode_records()
    assert all(r["outcome"] == "delivered" for r in records) and sum(r["collision"] for r in records) == 0
    assert turned_round, "nobody turned round anywhere: the check would see nothing"
    assert not [t for t in turned_round if t[1].split("-")[1] in ("x4y8", "x5y8")], turned_round
