"""Plot the adaptive and the fixed-noise Kalman filters' errors over flights (scripts/noise_plot.sh).

Each FLIGHT folder holds truth.csv (horizon simulate --flight) and adaptive.csv, fixed.csv
(horizon detect --filter kalman --noise adaptive|fixed). One row of panels per flight, roll and
pitch side by side: the raw detector's error, both filters' errors, and the adaptive filter's
±2σ (its roll_sigma_deg, pitch_sigma_deg columns).
"""
import argparse
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def column(rows, key):
    return np.array([float(r[key]) if r[key] else np.nan for r in rows])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("flights", nargs="+", type=pathlib.Path)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    fig, ax = plt.subplots(len(a.flights), 2, figsize=(11, 3.2 * len(a.flights)), squeeze=False)
    for i, flight in enumerate(a.flights):
        truth = list(csv.DictReader(open(flight / "truth.csv")))
        adaptive = list(csv.DictReader(open(flight / "adaptive.csv")))
        fixed = list(csv.DictReader(open(flight / "fixed.csv")))
        t = column(truth, "t_s")
        for k, angle in enumerate(("roll", "pitch")):
            true = column(truth, f"{angle}_deg")
            raw = column(adaptive, f"{angle}_raw_deg") - true
            ad = column(adaptive, f"{angle}_deg") - true
            fx = column(fixed, f"{angle}_deg") - true
            sigma = column(adaptive, f"{angle}_sigma_deg")
            p = ax[i][k]
            p.fill_between(t, -2 * sigma, 2 * sigma, color="tab:blue", alpha=0.15, lw=0, label="adaptive ±2σ")
            p.plot(t, raw, ".", ms=2.5, color="0.55", label="detector (raw)")
            p.plot(t, fx, "-", lw=1.0, color="tab:red", label="fixed noise")
            p.plot(t, ad, "-", lw=1.0, color="tab:blue", label="adaptive (default)")
            var = lambda e: np.nanvar(e)  # noqa: E731
            p.set_title(f"{flight.name}: {angle} error; variance/raw adaptive {var(ad) / var(raw):.2f}, "
                        f"fixed {var(fx) / var(raw):.2f}", fontsize=9)
            # The first frames' σ is the starting guess, far wider than a sharp flight's errors.
            span = np.nanpercentile(np.abs(np.concatenate([raw, ad, fx])), 99.5)
            p.set_ylim(-1.4 * span, 1.4 * span)
            p.set_ylabel("error (deg)")
            p.grid(alpha=0.3)
            if i == len(a.flights) - 1:
                p.set_xlabel("time (s)")
    ax[0][0].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)


if __name__ == "__main__":
    main()
