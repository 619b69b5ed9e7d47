"""The pomona Python module against the pomona CLI of the same build, on the same seeds."""
import json
import os
import struct
import subprocess
import zlib

import numpy as np
import pytest

import pomona

SRC = os.environ["POMONA_SOURCE_DIR"]
CLI = os.environ["POMONA_CLI"]
QUICKSTART = os.path.join(SRC, "scenarios", "quickstart.yaml")
FAST = {"perception.kind": "oracle", "strategy.kind": "global", "planner.max_iterations": 5000}


def read_png(path):
    """An 8-bit RGB or 16-bit grey PNG (as the CLI writes them) as a numpy array."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, colour = header[:4]
    channels = {0: 1, 2: 3}[colour]
    bpp = channels * depth // 8
    raw = zlib.decompress(idat)
    stride = w * bpp
    out = np.zeros((h, stride), np.uint8)
    prev = np.zeros(stride, np.int32)
    for y in range(h):
        f, line = raw[y * (stride + 1)], np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, np.int32)
        for x in range(stride):
            a = cur[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else b if pb <= pc else c
            cur[x] = (line[x] + p) & 0xFF
        out[y], prev = cur, cur
    if depth == 16:
        return out.view(">u2").reshape(h, w).astype(np.uint16)
    return out.reshape(h, w, channels) if channels > 1 else out.reshape(h, w)


def test_scenario_errors_are_the_clis():
    with pytest.raises(ValueError) as e:
        pomona.Scenario.load(QUICKSTART, overrides=["orchard.trees=many"])
    cli = subprocess.run([CLI, "validate", QUICKSTART, "--set", "orchard.trees=many"], capture_output=True, text=True)
    assert cli.returncode == 2
    assert str(e.value) in cli.stderr
    with pytest.raises(FileNotFoundError):
        pomona.Scenario.load(os.path.join(SRC, "no_such.yaml"))
    s = pomona.Scenario.load(QUICKSTART, overrides={"orchard.trees": 2}, seed=11)
    d = s.to_dict()
    assert d["orchard"]["trees"] == 2 and d["seed"] == 11 and s.seed == 11
    assert pomona.Scenario.from_dict(d).to_dict() == d


def test_orchard_arrays():
    s = pomona.Scenario.load(QUICKSTART, seed=3)
    o = pomona.generate_orchard(s)
    n = len(o.fruit_ids)
    assert n > 0 and o.fruit_centres.shape == (n, 3) and o.fruit_radii.shape == (n,)
    assert o.fruit_thresholds.shape == (n, 3) and (o.fruit_thresholds > 0).all()
    assert 0.03 < o.fruit_radii.min() and o.fruit_radii.max() < 0.06
    assert o.branches.shape[1] == 8 and len(o.leaf_centres) > 0
    again = pomona.generate_orchard(s)
    assert np.array_equal(again.fruit_centres, o.fruit_centres)


def test_render_equals_the_clis_pngs(tmp_path):
    s = pomona.Scenario.load(QUICKSTART, seed=3)
    f = pomona.render(s)
    h, w = f["camera"]["height"], f["camera"]["width"]
    assert f["rgb"].shape == (h, w, 3) and f["rgb"].dtype == np.uint8
    assert f["depth"].shape == (h, w) and f["depth"].dtype == np.float32
    assert f["instances"].shape == (h, w) and f["instances"].dtype == np.uint16
    subprocess.run([CLI, "render", QUICKSTART, "--seed", "3", "--camera", "base", "--out", str(tmp_path)],
                   check=True, capture_output=True)
    assert np.array_equal(read_png(tmp_path / "rgb.png"), f["rgb"])
    assert np.array_equal(read_png(tmp_path / "instances.png"), f["instances"])
    depth_mm = read_png(tmp_path / "depth.png").astype(np.int64)
    assert np.abs(depth_mm - np.round(f["depth"] * 1000).astype(np.int64)).max() <= 1
    labels = json.load(open(tmp_path / "labels.json"))
    assert [l["id"] for l in labels["fruits"]] == [l["id"] for l in f["fruits"]]
    ideal = pomona.render(s, noise=False)
    assert np.array_equal(ideal["rgb"], f["rgb"]) and not np.array_equal(ideal["depth"], f["depth"])
    assert np.array_equal(pomona.render(s)["depth"], f["depth"])  # seeded noise


def test_run_equals_the_clis(tmp_path):
    s = pomona.Scenario.load(QUICKSTART, overrides=FAST, seed=5)
    mine = pomona.run(s, episodes=1)
    args = [CLI, "run", QUICKSTART, "--seed", "5", "--episodes", "1", "--out", str(tmp_path)]
    for k, v in FAST.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args, check=True, capture_output=True)
    cli = json.load(open(tmp_path / "report.json"))

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if "wall" not in k}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x

    assert strip(mine["report"]) == strip(cli)
    assert mine["report"]["fruits_total"] > 0
