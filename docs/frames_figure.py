"""Draw docs/img/frames.png: one motion blended in the frames "start", "world" and "pair".

Run: python docs/frames_figure.py

Seven control poses that turn the body through 180°, first pose at 30° so that "start"
and "world" differ too; e = 0.15 (a body with a = 2, b = 0.3), unit weights, the
degree-6 casteljau motion. Left: the three centroid paths and the control polygon.
Right: the body drawn at eleven poses of "start" and of "pair".
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from shapemotion.motion import casteljau, transform_points  # noqa: E402

OUT = Path(__file__).resolve().parent / "img" / "frames.png"
A, B = 2.0, 0.3  # semi-axes of the body (an ellipse), e = B / A


def main():
    t = np.linspace(0, 1, 7)
    ctrl = np.column_stack([14 * t, 5 * np.sin(np.pi * t), np.deg2rad(30) + np.pi * t])
    s = np.linspace(0, 1, 400)
    e = B / A
    paths = {f: casteljau(ctrl, s, e=e, frame=f) for f in ("start", "world", "pair")}
    colours = {"start": "tab:blue", "world": "tab:orange", "pair": "tab:green"}
    phi = np.linspace(0, 2 * np.pi, 60)
    outline = np.column_stack([A * np.cos(phi), B * np.sin(phi)])

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    ax0.plot(ctrl[:, 0], ctrl[:, 1], "o--", color="0.5", label="control poses")
    for f, p in paths.items():
        ax0.plot(p[:, 0], p[:, 1], color=colours[f], label=f'frame="{f}"')
    ax0.set_title("centroid paths, 7 control poses turning 180°, e = 0.15")
    for f in ("start", "pair"):
        poses = casteljau(ctrl, np.linspace(0, 1, 11), e=e, frame=f)
        for verts in transform_points(poses, outline):
            ax1.fill(verts[:, 0], verts[:, 1], color=colours[f], alpha=0.25)
            ax1.plot(verts[:, 0], verts[:, 1], color=colours[f], lw=0.8)
    ax1.plot([], [], color=colours["start"], label='"start"')
    ax1.plot([], [], color=colours["pair"], label='"pair"')
    ax1.set_title("the body at 11 poses (ellipse a = 2, b = 0.3)")
    for ax in (ax0, ax1):
        ax.set_aspect("equal")
        ax.legend(loc="lower center")
        ax.grid(alpha=0.3)
    OUT.parent.mkdir(exist_ok=True)
    fig.savefig(OUT, dpi=100)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
