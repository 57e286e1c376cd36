#!/usr/bin/env python3
"""Cross-check of the tracking errors while picking (Table 6.3) from a trial database's stored
time series (`trial_samples`, 50 Hz by default) and trace (`transitions` notes), for campaigns
logged before the `picking_tracking` table existed. sortie itself computes them per control
period (100 Hz) in app/robot/robot_system.cc; this reproduces its rules at the sample rate:
a sample counts while a tracker is active (health.controller 1 or 2, i.e. active or converged),
the pose is valid and the position error is within the status monitor's 1 m divergence bound;
picking = PickingIntervals of app/trials/pick_observer.cc.

usage: scripts/picking_mae_from_samples.py DB [CAMPAIGN_ID]
Prints the mean over trials of each trial's MAE (x, y, z in cm, yaw in rad), while picking and
over the flight, and the number of trials in each.
"""
import math
import sqlite3
import struct
import sys
import zlib

END_NOTES = {"gripper_engaged", "abort_controllers", "object_dropped", "gripper_release"}


def channel(db, campaign, trial, name):
    row = db.execute(
        "SELECT encoding, fields, sample_count, data FROM trial_samples WHERE campaign_id = ? "
        "AND trial_index = ? AND channel = ?", (campaign, trial, name)).fetchone()
    if row is None:
        return None
    encoding, fields, count, data = row
    raw = zlib.decompress(data)
    fmt = "d" if encoding == "zlib-f64-columns" else "f"
    size = struct.calcsize(fmt)
    names = [f.split(":")[0] for f in fields.split(",")]
    columns = {}
    for i, field in enumerate(names):
        chunk = raw[i * count * size:(i + 1) * count * size]
        columns[field] = struct.unpack("<%d%s" % (count, fmt), chunk)
    return columns


def picking_intervals(db, campaign, trial):
    intervals, open_at, last = [], None, None
    for time, event, detail in db.execute(
            "SELECT sim_time, event, detail FROM transitions WHERE campaign_id = ? AND "
            "trial_index = ? ORDER BY sequence", (campaign, trial)):
        last = time
        if event == "visual_servo_pre_pick":
            if open_at is not None and time > open_at:
                intervals.append((open_at, time))
            open_at = time if (detail or "").startswith("marker ") else None
        elif event in END_NOTES:
            if open_at is not None and time > open_at:
                intervals.append((open_at, time))
            open_at = None
    if open_at is not None and last is not None and last > open_at:
        intervals.append((open_at, last))
    return intervals


def main():
    db = sqlite3.connect(sys.argv[1])
    campaign = int(sys.argv[2]) if len(sys.argv) > 2 else db.execute(
        "SELECT max(id) FROM campaigns").fetchone()[0]
    sums = {"picking": [], "flight": []}
    for (trial,) in db.execute("SELECT trial_index FROM trials WHERE campaign_id = ? ORDER BY "
                               "trial_index", (campaign,)).fetchall():
        time = channel(db, campaign, trial, "time")
        if time is None:
            continue
        pose = channel(db, campaign, trial, "pose")
        ref = channel(db, campaign, trial, "reference")
        health = channel(db, campaign, trial, "health")
        spans = picking_intervals(db, campaign, trial)
        per = {"picking": [0.0] * 5, "flight": [0.0] * 5}
        for k, t in enumerate(time["t"]):
            if health["controller"][k] not in (1.0, 2.0) or health["mocap_valid"][k] < 0.5:
                continue
            e = [pose[a][k] - ref[a][k] for a in ("x", "y", "z")]
            if not all(math.isfinite(v) for v in e) or math.sqrt(sum(v * v for v in e)) > 1.0:
                continue
            yaw = abs(math.remainder(pose["yaw"][k] - ref["yaw"][k], 2 * math.pi))
            values = [abs(e[0]), abs(e[1]), abs(e[2]), yaw, 1.0]
            phases = ["flight"] + (["picking"] if any(a <= t < b for a, b in spans) else [])
            for phase in phases:
                per[phase] = [s + v for s, v in zip(per[phase], values)]
        for phase, s in per.items():
            if s[4] > 0:
                sums[phase].append([v / s[4] for v in s[:4]])
    for phase in ("picking", "flight"):
        rows = sums[phase]
        if not rows:
            print(phase, "no samples")
            continue
        mean = [sum(r[i] for r in rows) / len(rows) for i in range(4)]
        print("%-8s trials %3d  MAE x %.2f cm  y %.2f cm  z %.2f cm  yaw %.4f rad" %
              (phase, len(rows), 100 * mean[0], 100 * mean[1], 100 * mean[2], mean[3]))


if __name__ == "__main__":
    main()
