#!/usr/bin/env python3
"""Converts PRBonn/pole-localization's global pole maps (.npz) to amm's layout CSV.

Usage: scripts/convert_pole_maps.py SOURCE_REPO_DIR OUT_DIR

SOURCE_REPO_DIR is a checkout of https://github.com/PRBonn/pole-localization (MIT licence);
each map is data/pole-dataset/<...>/globalmap_gt_cluster.npz, whose array `poleparams`
holds one pole per row (x, y in metres, then for NCLT a third column, the pole's width,
which amm does not use). The output is `x,y` with three decimals (millimetres), the rows
in the source's order, so the conversion is exact to 0.5 mm and reproducible byte for byte
(data/README.md lists the files and the source commit).
"""
import os
import sys

import numpy as np

MAPS = {
    "nclt.csv": "data/pole-dataset/NCLT/globalmap_gt_cluster.npz",
    "kitti09.csv": "data/pole-dataset/KITTI/kitti_label_09/globalmap_gt_cluster.npz",
    "kitti10.csv": "data/pole-dataset/KITTI/kitti_label_10/globalmap_gt_cluster.npz",
}


def convert(src: str, dst: str) -> int:
    poles = np.load(src)["poleparams"]
    if poles.ndim != 2 or poles.shape[1] < 2 or not np.isfinite(poles[:, :2]).all():
        raise SystemExit(f"{src}: poleparams is not an N x (2 or more) array of finite numbers")
    tmp = dst + ".tmp"
    with open(tmp, "w", encoding="ascii", newline="\n") as f:
        f.write("x,y\n")
        for x, y in poles[:, :2]:
            f.write(f"{x:.3f},{y:.3f}\n")
    os.replace(tmp, dst)
    return len(poles)


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    repo, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for name, rel in MAPS.items():
        n = convert(os.path.join(repo, rel), os.path.join(out, name))
        print(f"{name}: {n} poles from {rel}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
