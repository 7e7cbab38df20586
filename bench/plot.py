#!/usr/bin/env python3
"""Error against run time, one curve per method, from `shafts bench` results.json.

usage: plot.py results.json error_vs_time.png

x: median wall-clock frame time (ms, log); y: relative RMSE over the shafts region
against the converged ray march (log). Each point is one slice count (or ray-march
step count, froxel grid depth, or epipolar samples per line), labelled with n. A
method measured in several variants (interleaved slice offsets, a reduced shaft scale,
the cull mask off, a format override) gets one curve per variant. Uses Debian's
python3-matplotlib.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, dst):
    with open(src) as f:
        data = json.load(f)
    scenes = sorted({c["scene"] for c in data["configurations"]})
    fig, axes = plt.subplots(1, len(scenes), figsize=(6.5 * len(scenes), 4.8), squeeze=False)
    styles = {"subtract": "o-", "subtract32": "s--", "subtract_inplace": "v:",
              "fullvolume": "^-", "raymarch": "d-", "froxel": "P-",
              "epipolar": "X-"}
    def variant(c):
        """The configuration's curve within its method ("" for the plain one)."""
        parts = []
        if c.get("slice_offsets", "midpoint") == "interleaved":
            parts.append("interleaved")
        if c.get("epipolar_trees", False):
            parts.append("trees")
        if c.get("shaft_scale", 1) != 1:
            parts.append(f"scale {c['shaft_scale']:g}")
        if not c.get("shaft_culling", True):
            parts.append("unculled")
        if c.get("image_format_override"):
            parts.append(c["image_format_override"])
        return ", ".join(parts)

    for ax, scene in zip(axes[0], scenes):
        # Twenty distinct colours: with a method's variants there are more
        # curves than the default cycle's ten, and repeated colours paired
        # curves of different methods.
        ax.set_prop_cycle(color=plt.cm.tab20.colors)
        for method, style in styles.items():
            configs = [c for c in data["configurations"] if c["scene"] == scene and c["method"] == method]
            for v in sorted({variant(c) for c in configs}):
                pts = sorted(
                    (c["wall_ms"]["median"], c["errors"]["rel_rmse_shafts"], c["n"])
                    for c in configs
                    if variant(c) == v
                )
                xs, ys, ns = zip(*pts)
                ax.plot(xs, [max(y, 1e-6) for y in ys], style, label=method + (f" ({v})" if v else ""))
                for x, y, n in pts:
                    ax.annotate(str(n), (x, max(y, 1e-6)), fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("frame time, median wall ms (log)")
        ax.set_ylabel("relative RMSE over the shafts region (log)")
        ax.set_title(f"{scene}, {data['width']}x{data['height']}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"error against run time\n{data['device']}, commit {data['commit']}", fontsize=8)
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
