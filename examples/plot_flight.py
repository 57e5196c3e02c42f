"""Roll and pitch over a flight, from Python, plotted with matplotlib:

    build/horizon simulate out/flight --flight --frames 150
    PYTHONPATH=build/python /usr/bin/python3 examples/plot_flight.py out/flight --out flight.png

Reads the rendered flight's frames (PNG, through matplotlib), detects each with horizon.Pipeline,
filters them with horizon.Tracker fusing the flight's gyro (imu.csv), and plots both against the
renderer's truth (truth.csv), with the errors below. Writes the figure only to --out.
"""
import argparse
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import horizon  # noqa: E402


def read_csv(path):
    return list(csv.DictReader(open(path)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("flight", type=pathlib.Path, help="a folder written by horizon simulate --flight")
    ap.add_argument("--out", required=True, help="the figure to write (PNG, PDF, SVG)")
    ap.add_argument("--fps", type=float, default=30.0)
    a = ap.parse_args()
    pipeline = horizon.Pipeline(camera=str(a.flight / "camera.yaml"))
    tracker = horizon.Tracker()
    gyro = [(float(r["t_s"]), float(r["gx_rad_s"]), float(r["gy_rad_s"]), float(r["gz_rad_s"]))
            for r in read_csv(a.flight / "imu.csv")]
    truth = read_csv(a.flight / "truth.csv")
    t, raw, filt, true = [], [], [], []
    fed = 0
    for i, row in enumerate(truth):
        rgb = matplotlib.image.imread(a.flight / "images" / row["filename"])[..., :3]
        bgr = np.ascontiguousarray((rgb[..., ::-1] * 255 + 0.5).astype(np.uint8))
        ts = i / a.fps
        r = pipeline.process(bgr)
        upto = fed
        while upto < len(gyro) and gyro[upto][0] <= ts:
            upto += 1
        o = tracker.update(ts, r, gyro=gyro[fed:upto])
        fed = upto
        t.append(ts)
        raw.append((r.roll_deg, r.pitch_deg) if r.has_horizon else (np.nan, np.nan))
        filt.append((o["roll_deg"], o["pitch_deg"]) if o["has_attitude"] else (np.nan, np.nan))
        true.append((float(row["roll_deg"]), float(row["pitch_deg"])))
    t, raw, filt, true = np.array(t), np.array(raw, float), np.array(filt, float), np.array(true)
    fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True, gridspec_kw={"height_ratios": [2, 2, 1.4]})
    for k, name in enumerate(("roll", "pitch")):
        ax[k].plot(t, true[:, k], "k-", lw=1, label="truth")
        ax[k].plot(t, raw[:, k], ".", ms=3, color="tab:orange", label="detector (raw)")
        ax[k].plot(t, filt[:, k], "-", lw=1.2, color="tab:blue", label="Kalman + gyro")
        ax[k].set_ylabel(f"{name} (deg)")
        ax[k].grid(alpha=0.3)
    ax[0].legend(loc="upper right", fontsize=8)
    for k, name in enumerate(("roll", "pitch")):
        ax[2].plot(t, filt[:, k] - true[:, k], lw=1, label=f"{name} error, filtered")
    ax[2].set_ylabel("error (deg)")
    ax[2].set_xlabel("time (s)")
    ax[2].grid(alpha=0.3)
    ax[2].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    err = np.nanmean(np.abs(filt - true), axis=0)
    print(f"{len(t)} frames; mean |error| filtered: roll {err[0]:.3f} deg, pitch {err[1]:.3f} deg; figure {a.out}")


if __name__ == "__main__":
    main()
