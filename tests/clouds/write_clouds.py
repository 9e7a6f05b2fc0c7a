#!/usr/bin/env python3
"""Writes one seeded point cloud in every format amflat reads, with numpy alone: an independent
writer for test_occupancy_map. Usage: write_clouds.py OUTDIR.

OUTDIR/reference.txt holds the points (x y z, 17 significant digits) as every file stores
them: float32 values (as doubles) for the float32 files; cloud_be.ply stores doubles, and
reference_double.txt holds those.
"""
import sys

import numpy as np

out = sys.argv[1]
rng = np.random.default_rng(7)
n = 257
xyz64 = rng.uniform(-3.0, 3.0, size=(n, 3))
xyz32 = xyz64.astype(np.float32)
intensity = rng.integers(0, 256, size=n).astype(np.uint8)
confidence = rng.uniform(0.0, 1.0, size=n)


def text(points):
    return "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in points.astype(np.float64).tolist())


with open(f"{out}/reference.txt", "w") as f:
    f.write(text(xyz32))
with open(f"{out}/reference_double.txt", "w") as f:
    f.write(text(xyz64))

# PLY ascii: an intensity column after z, and a face element after the vertices.
with open(f"{out}/cloud_ascii.ply", "w") as f:
    f.write(f"ply\nformat ascii 1.0\ncomment numpy writer\nelement vertex {n}\n"
            "property float x\nproperty float y\nproperty float z\nproperty uchar intensity\n"
            "element face 0\nproperty list uchar int vertex_indices\nend_header\n")
    for (x, y, z), i in zip(xyz32.astype(np.float64).tolist(), intensity.tolist()):
        f.write(f"{x!r} {y!r} {z!r} {i}\n")

# PLY binary little endian: intensity first, then x y z (float32), then a double.
rec = np.dtype([("intensity", "u1"), ("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("confidence", "<f8")])
data = np.empty(n, dtype=rec)
data["intensity"], data["confidence"] = intensity, confidence
data["x"], data["y"], data["z"] = xyz32[:, 0], xyz32[:, 1], xyz32[:, 2]
with open(f"{out}/cloud_le.ply", "wb") as f:
    f.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty uchar intensity\n"
             "property float x\nproperty float y\nproperty float z\nproperty double confidence\nend_header\n").encode())
    f.write(data.tobytes())

# PLY binary big endian, doubles.
rec = np.dtype([("x", ">f8"), ("y", ">f8"), ("z", ">f8")])
data = np.empty(n, dtype=rec)
data["x"], data["y"], data["z"] = xyz64[:, 0], xyz64[:, 1], xyz64[:, 2]
with open(f"{out}/cloud_be.ply", "wb") as f:
    f.write((f"ply\nformat binary_big_endian 1.0\nelement vertex {n}\nproperty double x\n"
             "property double y\nproperty double z\nend_header\n").encode())
    f.write(data.tobytes())

# PCD ascii and binary (PCL's layout): x y z float32 and an rgb packed as U4.
rgb = rng.integers(0, 2**24, size=n).astype(np.uint32)
header = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n"
          f"TYPE F F F U\nCOUNT 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n")
with open(f"{out}/cloud_ascii.pcd", "w") as f:
    f.write(header + "DATA ascii\n")
    for (x, y, z), c in zip(xyz32.astype(np.float64).tolist(), rgb.tolist()):
        f.write(f"{x!r} {y!r} {z!r} {c}\n")
rec = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
data = np.empty(n, dtype=rec)
data["x"], data["y"], data["z"], data["rgb"] = xyz32[:, 0], xyz32[:, 1], xyz32[:, 2], rgb
with open(f"{out}/cloud_binary.pcd", "wb") as f:
    f.write((header + "DATA binary\n").encode())
    f.write(data.tobytes())

# XYZ: x y z per line (and a comment line).
with open(f"{out}/cloud.xyz", "w") as f:
    f.write("# x y z\n" + text(xyz32))
