#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets into fuzz/corpus/<target>/ (committed; rerun after
changing a target's input format or the shipped files they copy).

pointcloud, image: the fuzz::Reader format of fuzz_pointcloud.cpp / fuzz_image.cpp (valid messages
as the sim and a velodyne / D435 driver publish them, and near-valid ones the validator refuses).
scenario, sim_config, manifest: the shipped files plus near-valid edits (unknown key, wrong type,
missing field, out-of-range value, self-referencing mixture).
Inputs that once crashed a target (crash_*, timeout_* in fuzz/corpus/) are copied in by hand from
.catkin_ws/build_fuzz/artifacts/ and kept as regression seeds; this script leaves them alone.
"""

import json
import math
import struct
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"
EMPTY_FRAME, ZERO_STAMP, BIG_ENDIAN, FIT = 1, 2, 4, 8
FLOAT32, UINT16, FLOAT64 = 7, 4, 8


def s8(text: bytes) -> bytes:
    return bytes([len(text)]) + text


def cloud(flags, fields, height, width, point_step, row_step, data=b""):
    out = bytes([flags, len(fields)])
    for name, offset, datatype, count in fields:
        out += s8(name) + struct.pack("<IBI", offset, datatype, count)
    return out + struct.pack("<IIII", height, width, point_step, row_step) + data


def velodyne_points(n):
    """x y z intensity (float32) ring (uint16), point_step 18 (packed)."""
    data = b""
    for i in range(n):
        a = 2 * math.pi * i / n
        r = float("nan") if i % 5 == 0 else 3.0 + i % 3
        data += struct.pack("<ffffH", r * math.cos(a), r * math.sin(a), 0.1 * (i % 4), 1.0, i % 16)
    return data


VELODYNE = [
    (b"x", 0, FLOAT32, 1),
    (b"y", 4, FLOAT32, 1),
    (b"z", 8, FLOAT32, 1),
    (b"intensity", 12, FLOAT32, 1),
    (b"ring", 16, UINT16, 1),
]


def image(flags, encoding, height, width, step, data=b""):
    return bytes([flags]) + s8(encoding) + struct.pack("<III", height, width, step) + data


def write(target, name, content):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(content if isinstance(content, bytes) else content.encode())


def main():
    pts = velodyne_points(16)
    write("pointcloud", "velodyne_16", cloud(0, VELODYNE, 1, 16, 18, 18 * 16, pts))
    write("pointcloud", "organized_4x4_padded", cloud(FIT, VELODYNE, 4, 4, 20, 84))
    write("pointcloud", "xyz_only", cloud(FIT, VELODYNE[:3], 2, 8, 12, 96))
    write("pointcloud", "missing_z", cloud(FIT, VELODYNE[:2], 1, 8, 12, 96))
    write(
        "pointcloud",
        "z_float64",
        cloud(FIT, VELODYNE[:2] + [(b"z", 8, FLOAT64, 1)], 1, 4, 16, 64),
    )
    write("pointcloud", "field_beyond_step", cloud(FIT, VELODYNE, 1, 4, 16, 64))
    write("pointcloud", "short_data", cloud(0, VELODYNE, 1, 16, 18, 288, pts[:100]))
    write("pointcloud", "big_endian", cloud(FIT | BIG_ENDIAN, VELODYNE[:3], 1, 4, 12, 48))
    write("pointcloud", "empty", cloud(FIT, VELODYNE[:3], 0, 0, 12, 0))

    depth32 = b"".join(
        struct.pack("<f", [0.0, 1.5, float("nan"), 12.0][i % 4]) for i in range(8 * 6)
    )
    depth16 = b"".join(struct.pack("<H", [0, 1500, 65535][i % 3]) for i in range(8 * 6))
    write("image", "32fc1_8x6", image(0, b"32FC1", 6, 8, 32, depth32))
    write("image", "16uc1_8x6", image(0, b"16UC1", 6, 8, 16, depth16))
    write("image", "32fc1_padded_rows", image(FIT, b"32FC1", 6, 8, 40))
    write("image", "16uc1_96x64", image(FIT, b"16UC1", 64, 96, 192))
    write("image", "rgb8", image(FIT, b"rgb8", 6, 8, 24))
    write("image", "odd_step", image(FIT, b"32FC1", 6, 8, 34))
    write("image", "short_data", image(0, b"16UC1", 6, 8, 16, depth16[:50]))
    write("image", "zero_width", image(FIT, b"32FC1", 6, 0, 0))

    for f in [
        "mission_1.yaml",
        "generalization_2.yaml",
        "training.yaml",
        "training_broad.yaml",
        "broad/walls.yaml",
        "broad/rows.yaml",
        "validation/baffles.yaml",
    ]:
        write("scenario", f.replace("/", "_"), (ROOT / "scenarios" / f).read_text())
    m1 = (ROOT / "scenarios" / "mission_1.yaml").read_text()
    write("scenario", "near_unknown_key.yaml", m1 + "\nunknown_key: 1\n")
    write("scenario", "near_bad_type.yaml", m1.replace("x_max:", "x_max: [", 1))
    write(
        "scenario",
        "mixture_self.yaml",
        "mixture:\n  - {file: fuzz.yaml, weight: 1.0}\n",
    )
    write(
        "scenario",
        "mixture_long_name.yaml",
        "mixture:\n  - {file: " + "a" * 300 + ".yaml}\n",
    )

    sim = (ROOT / "config" / "sim.yaml").read_text()
    write("sim_config", "sim.yaml", sim)
    write("sim_config", "near_unknown_key.yaml", sim + "\nextra: {a: 1}\n")
    write("sim_config", "near_zero_dt.yaml", sim.replace("dt_s: 0.1", "dt_s: 0.0"))
    write(
        "sim_config",
        "near_string_bins.yaml",
        sim.replace("num_bins: 128", "num_bins: many"),
    )
    write("sim_config", "small.yaml", "uav: {dt_s: 0.05}\nlidar: {rings: 4}\n")
    write(
        "sim_config", "goal_guide.yaml", sim.replace("    enabled: false ", "    enabled: true ", 1)
    )

    manifest = json.loads((ROOT / "models" / "sacp_fusion" / "manifest.json").read_text())
    write("manifest", "sacp_fusion.json", json.dumps(manifest, indent=2))
    lidar = json.loads(json.dumps(manifest))
    lidar["sensors"] = "lidar"
    del lidar["files"]["depth_encoder"]
    write("manifest", "lidar_only.json", json.dumps(lidar))
    guided = json.loads(json.dumps(manifest))  # a goal guide's section, as the exporter writes it
    guided["observation"]["state"]["guide"] = {
        "enabled": True,
        "resolution_m": 0.15,
        "clearance_m": 1.05,
        "preferred_clearance_m": 1.6,
        "clearance_weight": 2.0,
        "boundary_margin_m": 0.5,
        "lookahead_m": 1.0,
        "value": "",
    }
    write("manifest", "goal_guide.json", json.dumps(guided))
    for name, edit in [
        (
            "empty_lidar_shape.json",
            lambda m: m["observation"]["lidar"].__setitem__("shape", []),
        ),
        (
            "short_feature_shape.json",
            lambda m: m["outputs"]["depth_encoder"].__setitem__("shape", [-1]),
        ),
        ("version_2.json", lambda m: m.__setitem__("manifest_version", 2)),
        ("missing_actor.json", lambda m: m["files"].__setitem__("actor", "none.pt")),
        (
            "string_bins.json",
            lambda m: m["observation"]["lidar"].__setitem__("shape", ["128"]),
        ),
    ]:
        m = json.loads(json.dumps(manifest))
        edit(m)
        write("manifest", name, json.dumps(m))
    write("manifest", "truncated.json", json.dumps(manifest)[:300])


if __name__ == "__main__":
    main()
