#!/usr/bin/python3
"""Draws a rig's derived scene (the /<rig>/scene and /<rig>/tf messages the
Foxglove bridge serves and `rockex-recorder --with-scene` records) as a PNG
of the x-z plane, from a recording, without Foxglove: a check of what the
3-D panel would show where no Foxglove build can run.

usage: node tests/js/mcap_decode.mjs FILE.mcap | python3 docs/foxglove_render.py RIG OUT.png [STEP]
   or, live (what a Foxglove client decoded from the bridge):
       node tests/js/foxglove_client.mjs --url ws://127.0.0.1:8765 --rig RIG --dump live.jsonl
       python3 docs/foxglove_render.py RIG OUT.png < live.jsonl
  STEP: draw the scene after the STEP-th transform of the bucket (default: the last).
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def planar(q):
    """The planar angle of a rotation about -y (rig_scene.h)."""
    return -2.0 * math.atan2(q["y"], q["w"])


def main():
    rig, out = sys.argv[1], sys.argv[2]
    want = int(sys.argv[3]) if len(sys.argv) > 3 else None
    scenes, tfs, bucket_tfs = [], {}, 0
    scene_at = None
    for line in sys.stdin:
        m = json.loads(line)
        if m["topic"] == f"/{rig}/tf":
            f = m["fields"]
            tfs[f["child_frame_id"]] = f
            if f["child_frame_id"] == f"{rig}/bucket":
                bucket_tfs += 1
        elif m["topic"] == f"/{rig}/scene":
            scenes.append((m["fields"], dict(tfs)))
            if want is not None and bucket_tfs >= want and scene_at is None:
                scene_at = scenes[-1]
    if not scenes:
        sys.exit("no scene messages for rig " + rig)
    scene, frames = scene_at or scenes[-1]
    fig, ax = plt.subplots(figsize=(9, 5))

    def to_world(frame_id, x, z):
        if frame_id == "world":
            return x, z
        tf = frames.get(frame_id)
        if tf is None:
            return None
        th = planar(tf["rotation"])
        c, s = math.cos(th), math.sin(th)
        return tf["translation"]["x"] + c * x - s * z, tf["translation"]["z"] + s * x + c * z

    def rgb(col):
        return (col["r"], col["g"], col["b"], col["a"])

    for e in scene["entities"]:
        fid = e["frame_id"]
        for ln in e["lines"]:
            pts = [to_world(fid, p["x"], p["z"]) for p in ln["points"]]
            if any(p is None for p in pts):
                continue
            if ln["type"] == 1:
                pts.append(pts[0])
            ax.plot([p[0] for p in pts], [p[1] for p in pts], color=rgb(ln["color"]), lw=1.5)
        for sp in e["spheres"]:
            p = to_world(fid, sp["pose"]["position"]["x"], sp["pose"]["position"]["z"])
            if p:
                ax.plot(*p, "o", color=rgb(sp["color"]), ms=5)
        for ar in e["arrows"]:
            p = to_world(fid, ar["pose"]["position"]["x"], ar["pose"]["position"]["z"])
            th = planar(ar["pose"]["orientation"])
            length = ar["shaft_length"] + ar["head_length"]
            ax.annotate("", xy=(p[0] + length * math.cos(th), p[1] + length * math.sin(th)), xytext=p,
                        arrowprops=dict(arrowstyle="->", color=rgb(ar["color"]), lw=2))
        for tx in e["texts"]:
            p = to_world(fid, tx["pose"]["position"]["x"], tx["pose"]["position"]["z"])
            ax.text(p[0], p[1], tx["text"], fontsize=8, family="monospace", va="bottom")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"/{rig}/scene")
    ax.grid(alpha=0.3)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    print(f"{out}: {len(scene['entities'])} entities, {len(scenes)} scene messages")


if __name__ == "__main__":
    main()
