#!/usr/bin/env python3
"""A sweep's contact sheet: its images as one grid of labelled thumbnails.

usage: contact_sheet.py summary.json contact_sheet.png [--rows KEY] [--columns KEY]

Reads the summary `shafts batch ... --summary` writes (summary.json, beside the images)
and draws one thumbnail per image. The settings that vary lay out the grid: the columns
are one key's values (--columns; default the last key, the one the manifest varies
fastest), the rows each combination of the others (--rows puts that key first; default
the manifest's order). Width and height count as one key, size, when both vary; so does
the scene when there are several. A failed item's cell shows its error. Uses Debian's
python3-matplotlib; exits 3, writing nothing, without it. The PNG is written atomically.
"""
import argparse
import json
import os
import sys
import tempfile
import textwrap

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(3)


def value_text(v):
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, float):
        return f"{v:g}"
    return "-" if v is None else str(v)


def sort_key(v):
    """Numbers by value, sizes by width then height, text by itself; missing first."""
    if v is None:
        return (0, 0, "")
    if isinstance(v, (int, float)):
        return (1, v, "")
    if isinstance(v, str) and "x" in v and v.replace("x", "", 1).isdigit():
        w, h = v.split("x")
        return (2, int(w) * 100000 + int(h), "")
    return (3, 0, str(v))


def layout_keys(summary):
    """The keys that vary, as the sheet names them, with each image's values."""
    keys = list(summary["keys"])
    if "width" in keys and "height" in keys:
        keys[keys.index("width")] = "size"
        keys.remove("height")
    if len({img["scene"] for img in summary["images"]}) > 1:
        keys.insert(0, "scene")

    def values(img):
        s = img["settings"]
        out = {}
        for k in keys:
            if k == "size":
                out[k] = f"{s.get('width')}x{s.get('height')}"
            elif k == "scene":
                out[k] = os.path.basename(img["scene"])
            else:
                out[k] = s.get(k)
        return out

    return keys, values


def main():
    ap = argparse.ArgumentParser(description="A sweep's contact sheet from its summary.json.")
    ap.add_argument("summary")
    ap.add_argument("png")
    ap.add_argument("--rows", help="the key whose values start each row's label")
    ap.add_argument("--columns", help="the key whose values are the columns")
    args = ap.parse_args()
    with open(args.summary) as f:
        summary = json.load(f)
    folder = os.path.dirname(os.path.abspath(args.summary))
    images = summary["images"]
    if not images:
        sys.exit("contact_sheet.py: the summary lists no images")
    keys, values = layout_keys(summary)
    for given in (args.rows, args.columns):
        if given is not None and given not in keys:
            sys.exit(f"contact_sheet.py: {given}: not a key that varies (those are: {', '.join(keys) or 'none'})")
    column_key = args.columns or (keys[-1] if keys else None)
    row_keys = [k for k in keys if k != column_key]
    if args.rows:
        row_keys.remove(args.rows)
        row_keys.insert(0, args.rows)
    cells = [(values(img), img) for img in images]
    column_values = sorted({v[column_key] for v, _ in cells}, key=sort_key) if column_key else [None]
    row_values = sorted({tuple(v[k] for k in row_keys) for v, _ in cells},
                        key=lambda t: [sort_key(x) for x in t])
    grid = {}
    for v, img in cells:
        grid.setdefault((tuple(v[k] for k in row_keys), v[column_key] if column_key else None), []).append(img)

    # Cells as wide as 2.6 in, as tall as the first image's aspect asks.
    aspect = 9 / 16
    for img in images:
        s = img["settings"]
        frame = img.get("frame") or {}
        w, h = frame.get("width", s.get("width")), frame.get("height", s.get("height"))
        if w and h:
            aspect = h / w
            break
    cw, ch = 2.6, 2.6 * aspect
    label_w = 1.6 if row_keys else 0.2
    fig_w = label_w + cw * len(column_values) + 0.2
    fig_h = 0.9 + (ch + 0.25) * len(row_values)
    fig, axes = plt.subplots(len(row_values), len(column_values), figsize=(fig_w, fig_h),
                             squeeze=False)
    fig.subplots_adjust(left=label_w / fig_w, right=1 - 0.2 / fig_w, top=1 - 0.75 / fig_h,
                        bottom=0.15 / fig_h, wspace=0.04, hspace=0.12 / ch * 1.5)
    for r, row in enumerate(row_values):
        for c, col in enumerate(column_values):
            ax = axes[r][c]
            ax.set_box_aspect(aspect)  # a failed item's cell as large as an image's
            ax.set_xticks([])
            ax.set_yticks([])
            found = grid.get((row, col), [])
            if r == 0 and column_key:
                ax.set_title(f"{column_key} {value_text(col)}", fontsize=10)
            if c == 0 and row_keys:
                ax.set_ylabel("\n".join(f"{k} {value_text(x)}" for k, x in zip(row_keys, row)),
                              fontsize=10, rotation=0, ha="right", va="center", labelpad=8)
            if not found:
                ax.set_axis_off()
                continue
            img = found[0]
            png = os.path.join(folder, (img.get("files") or {}).get("png", ""))
            if img["status"] == "rendered" and os.path.isfile(png):
                ax.imshow(mpimg.imread(png), interpolation="lanczos")
            else:
                why = img.get("error") or "no image"
                ax.set_facecolor("#f4dcdc")
                ax.text(0.5, 0.5, "failed\n" + textwrap.fill(why, 34)[:200], ha="center",
                        va="center", fontsize=6.5, color="#901010", transform=ax.transAxes)
            if len(found) > 1:
                ax.text(0.98, 0.02, f"+{len(found) - 1}", ha="right", va="bottom", fontsize=7,
                        color="white", transform=ax.transAxes)
    commits = sorted({img.get("commit") or "?" for img in images})
    devices = sorted({(img.get("device") or {}).get("name", "") for img in images} - {""})
    failed = sum(img["status"] == "failed" for img in images)
    title = f"{len(images)} images" + (f", {failed} failed" if failed else "")
    fig.suptitle(title + "\ncommit " + ", ".join(commits) + ("  ·  " + ", ".join(devices) if devices else ""),
                 fontsize=9)
    out_dir = os.path.dirname(os.path.abspath(args.png))
    fd, tmp = tempfile.mkstemp(dir=out_dir, prefix=".contact_sheet.", suffix=".png")
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=100)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make it the owner's alone
        os.replace(tmp, args.png)
    except BaseException:
        os.unlink(tmp)
        raise


if __name__ == "__main__":
    main()
