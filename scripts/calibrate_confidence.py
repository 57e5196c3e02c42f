#!/usr/bin/env python3
"""Fit the GHLD confidence model (ConfidenceParams in include/horizon/ghld.hpp).

    scripts/calibrate_confidence.py [--build build] [--dev DIR] [--out out/calibration] [--frames N]
                                    [--reuse-renders] [--refit daylight,dark,haze|none]

Renders the training views with `horizon simulate` (seeds 101-116, none of them used by
scripts/stress_table.sh), runs `horizon eval` on them and on the dev set, and fits a logistic
model of "the line passes" (angle error < 5 deg, |drho| < 5 % of H) on the evidence of every line,
reported or candidate. Prints:
  * the weights, as the C++ lines of GhldParams::tuned() (the models not named by --refit are the
    build's own, read from eval.json "confidence_model", and every table scores those);
  * a flight-disjoint check: fitted on dev flights a/b/c + renders, scored on d/da/e, and back;
  * per set and threshold: lines kept, passing lines lost, failing lines kept;
  * the largest difference between this script's probability and the C++ one under the model
    the build carries (eval.json "confidence_model"), which checks that the features agree.
Standard library only: Newton's method on the L2-penalised log-likelihood.
"""
import argparse
import json
import math
import os
import subprocess
import sys

# The training views: (name, seed, simulate options).
TRAIN_SETS = [
    ("random", 101, []),
    ("osd_letterbox_jpeg75", 102, ["--osd", "--letterbox", "--jpeg-quality", "75"]),
    ("thin_sky", 103, ["--thin-sky"]),
    ("no_horizon", 104, ["--no-horizon"]),
    ("jpeg40", 105, ["--jpeg-quality", "40"]),
]
# The thermal views (`--thermal`, seeds 106-108): the lines whose sky was taken as the darker side
# get a model of their own (ConfidenceParams::dark), fitted on every such line. Fitted together
# with daylight lines, the shared weights kept visible no-horizon lines.
DARK_SETS = [
    ("thermal_land", 106, ["--thermal"]),
    ("thermal_sea", 107, ["--thermal", "--surface", "sea"]),
    ("thermal_no_horizon", 108, ["--thermal", "--no-horizon"]),
]
# Seeds 112-116: thermal cores often carry a narrow lens (30-50 deg), under which the sky's warming
# toward the horizon fills much of the frame and the horizon often lies near the frame's edge; an
# overcast deck is a common sky. The thermal skylines are there because the dark model sees no real
# frame: without them the only horizons it learnt from were straight to the pixel, and it took any
# ragged line for a wrong one (a tree line, a roofline).
DARK_SETS += [
    ("thermal_narrow_lens", 112, ["--thermal", "--hfov", "40"]),
    ("thermal_narrow_lens_sea", 113, ["--thermal", "--hfov", "45", "--surface", "sea"]),
    ("thermal_overcast", 114, ["--thermal", "--overcast"]),
    ("thermal_trees", 115, ["--thermal", "--skyline", "trees"]),
    ("thermal_hills", 116, ["--thermal", "--skyline", "hills"]),
]
# The hazy views (seeds 109-111): the lines the haze's shape placed (evidence "haze_placed") get a
# model of their own (ConfidenceParams::haze), fitted on every such line, the dev set's too.
HAZE_SETS = [
    ("haze_1200", 109, ["--visibility", "1200"]),
    ("haze_2500", 110, ["--visibility", "2500"]),
    ("haze_no_horizon", 111, ["--visibility", "1200", "--no-horizon"]),
]
# The daylight model is not fitted on skylines (trees, buildings, hills): their lines are the
# clutter's top, right in roll and biased in pitch by the clutter's height, so whether one "passes"
# against the true horizon says how tall the clutter is, which nothing in one frame measures; the
# dev set's real horizons show it ragged lines that pass. The dark model has no real frames, so it
# takes the thermal skylines above despite that.
AGAINST_PRIOR_WEIGHT = -math.log(2.0)  # fixed: eval has no prior; disagreeing halves the odds
L2 = 1.0
THRESHOLDS = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]


class Features(list):
    """The model's inputs, and which model takes them: `haze` for a line placed in haze (a dark
    sky's lines are told by their sky_darker feature)."""
    haze = False


def features(e):
    """The model's inputs, as confidence_features() in src/ghld/confidence.cpp computes them."""
    lg = lambda f: math.log(min(max(f, 0.01), 1.0))
    sf = e["sky_fraction"]
    x = Features([lg(e["sky_score"]), lg(e["support"]), lg(e["smoothness"]), lg(e["sharpness"]),
            lg(2.0 * min(sf, 1.0 - sf)), math.log(min(max(e["residual"], 1e-3), 1.0)), lg(e["span"]),
            1.0 if e["sky_darker"] else 0.0, 1.0 if e["thin_sky"] else 0.0, 1.0 if e["against_prior"] else 0.0])
    x.haze = bool(e.get("haze_placed")) and not e["sky_darker"]
    return x


FITTED = 8  # the first 8 features are fitted; thin_sky is held at 0 and against_prior fixed
DARK_FITTED = 7  # the dark model's lines all have sky_darker = 1: that weight is the bias's
SKY_DARKER = 7
RESIDUAL = 5
# The dark model takes the daylight model's residual weight instead of fitting its own: the
# thermal renders' horizons are straight to the pixel (every passing line off a skyline has the
# least residual the histogram measures), so fitted on them the weight learns that any residual
# marks a wrong line, and a real thermal horizon, as ragged as the dev set's, would pay for it.
# Only the daylight fit sees real frames.


def sigmoid(z):
    return 1.0 / (1.0 + math.exp(-max(-40.0, min(40.0, z))))


DARK_MODEL = None  # (bias, weights) of the lines of a dark sky, once fitted
HAZE_MODEL = None  # and of the lines placed in haze


def predict(bias, weights, x, dark=None, haze=None):
    """The probability under (bias, weights), or under `dark` (default DARK_MODEL) for a line of a
    dark sky, or `haze` (default HAZE_MODEL) for a line placed in haze, as
    confidence_from_evidence() does."""
    dark = dark if dark is not None else DARK_MODEL
    haze = haze if haze is not None else HAZE_MODEL
    if x[SKY_DARKER] and dark:
        bias, weights = dark
    elif getattr(x, "haze", False) and haze:
        bias, weights = haze
    return sigmoid(bias + sum(w * v for w, v in zip(weights, x)))


def solve(a, b):
    """Gaussian elimination with partial pivoting."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            for k in range(c, n + 1):
                m[r][k] -= f * m[c][k]
    x = [0.0] * n
    for r in reversed(range(n)):
        x[r] = (m[r][n] - sum(m[r][k] * x[k] for k in range(r + 1, n))) / m[r][r]
    return x


def fit(samples, fitted=FITTED, fixed=None):
    """samples: (features, passed). Fits the bias and the first `fitted` weights but those held at
    the values `fixed` gives ({index: weight}). Returns (bias, weights) with the fixed weights in
    place."""
    fixed = fixed or {}
    free = [i for i in range(fitted) if i not in fixed]
    d = len(free) + 1
    held = [sum(w * x[i] for i, w in fixed.items()) + AGAINST_PRIOR_WEIGHT * x[-1] for x, _ in samples]
    beta = [-sum(held) / len(held)] + [0.0] * (d - 1)  # start where the held weights cancel on average
    for _ in range(100):
        g = [0.0] * d
        h = [[0.0] * d for _ in range(d)]
        for (x, y), offset in zip(samples, held):
            a = [1.0] + [x[i] for i in free]
            p = sigmoid(sum(b * v for b, v in zip(beta, a)) + offset)
            for i in range(d):
                g[i] += (p - y) * a[i]
                for j in range(d):
                    h[i][j] += p * (1 - p) * a[i] * a[j]
        for i in range(1, d):
            g[i] += L2 * beta[i]
            h[i][i] += L2
        step = solve(h, g)
        beta = [b - s for b, s in zip(beta, step)]
        if max(abs(s) for s in step) < 1e-10:
            break
    weights = [0.0] * (len(samples[0][0]) - 1)
    for i, b in zip(free, beta[1:]):
        weights[i] = b
    for i, w in fixed.items():
        weights[i] = w
    return beta[0], weights + [AGAINST_PRIOR_WEIGHT]


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def evaluate(horizon, dataset, out, camera=None):
    cmd = [horizon, "eval", dataset, "-q", "--out", out]
    if camera:
        cmd += ["--camera", camera]
    run(cmd)
    return json.load(open(os.path.join(out, "eval.json")))


def lines_of(j, truth_csv=None):
    """(filename, features, passed, C++ confidence) of every frame with a line. With the renderer's
    truth, a line passes only with its sky on the right side too (roll within 5 deg): the line
    labels have no side, and a thermal line read the wrong way up is the attitude upside down."""
    roll = {}
    if truth_csv and os.path.exists(truth_csv):
        import csv
        roll = {r["filename"]: float(r["roll_deg"]) for r in csv.DictReader(open(truth_csv))}
    def passed(f):
        if not f["line_pass"]:
            return 0.0
        if f["filename"] in roll and f["roll_deg"] is not None:
            return 1.0 if abs((f["roll_deg"] - roll[f["filename"]] + 180) % 360 - 180) < 5 else 0.0
        return 1.0
    return [(f["filename"], features(f["evidence"]), passed(f), f["confidence"])
            for f in j["frames"] if f["predicted_has"] or f["candidate"]]


def flight(filename):
    return filename.split("-")[0].rstrip("0123456789")


def table(sets, bias, weights, header=True):
    if header:
        print("| set | lines | " + " | ".join(f"≥ {t:.1f}: kept / pass lost / fail kept" for t in THRESHOLDS) + " |")
        print("|---|---|" + "---|" * len(THRESHOLDS))
    for name, lines in sets:
        cells = []
        for t in THRESHOLDS:
            kept = [(y, predict(bias, weights, x) >= t) for _, x, y, _ in lines]
            cells.append(f"{sum(k for _, k in kept)} / {sum(1 for y, k in kept if y and not k)} / "
                         f"{sum(1 for y, k in kept if k and not y)}")
        print(f"| {name} | {len(lines)} | " + " | ".join(cells) + " |")


def reliability(name, lines, bias, weights):
    bins = [[0, 0] for _ in range(5)]
    for _, x, y, _ in lines:
        b = bins[min(4, int(predict(bias, weights, x) * 5))]
        b[0] += 1
        b[1] += int(y)
    cells = [f"{100 * p / n:.0f} % of {n}" if n else "–" for n, p in bins]
    print(f"| {name} | " + " | ".join(cells) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--dev", default="../shared/data/horizon-uav-dev")
    ap.add_argument("--out", default="out/calibration")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--reuse-renders", action="store_true", help="keep views already rendered in --out")
    ap.add_argument("--refit", default="daylight,dark,haze",
                    help="the models to fit, comma-separated, or none; the others are the build's own")
    a = ap.parse_args()
    refit = set(a.refit.split(",")) - {"none"}
    if not refit <= {"daylight", "dark", "haze"}:
        sys.exit(f"calibrate_confidence: --refit {a.refit}: the models are daylight, dark and haze")
    horizon = os.path.join(a.build, "horizon")
    if not os.path.isdir(a.dev):
        sys.exit(f"calibrate_confidence: {a.dev}: the dev set is not there")
    os.makedirs(a.out, exist_ok=True)
    sets = []
    dev = evaluate(horizon, a.dev, os.path.join(a.out, "dev"))
    model = dev.get("confidence_model")
    sets.append(("dev", lines_of(dev)))
    for name, seed, opts in TRAIN_SETS + DARK_SETS + HAZE_SETS:
        d = os.path.join(a.out, name)
        if not (a.reuse_renders and os.path.exists(os.path.join(d, "truth.csv"))):
            run([horizon, "simulate", d, "--frames", str(a.frames), "--seed", str(seed)] + opts)
        j = evaluate(horizon, d, os.path.join(d, "eval"), os.path.join(d, "camera.yaml"))
        sets.append((name, lines_of(j, os.path.join(d, "truth.csv"))))

    samples = [(x, y) for _, lines in sets for _, x, y, _ in lines if not x[SKY_DARKER] and not x.haze]
    dark_samples = [(x, y) for _, lines in sets for _, x, y, _ in lines if x[SKY_DARKER]]
    haze_samples = [(x, y) for _, lines in sets for _, x, y, _ in lines if x.haze]
    kept = refit != {"daylight", "dark", "haze"}
    if kept and not (model and model.get("calibrated") and "dark" in model and "haze" in model):
        sys.exit("calibrate_confidence: --refit: the build carries no calibrated model to keep")
    bias, weights = fit(samples) if "daylight" in refit else (model["bias"], model["weights"])
    dark_fixed = {RESIDUAL: weights[RESIDUAL]}
    dark_bias, dark_weights = (fit(dark_samples, DARK_FITTED, dark_fixed) if "dark" in refit else
                               (model["dark"]["bias"], model["dark"]["weights"]))
    haze_bias, haze_weights = fit(haze_samples) if "haze" in refit else (model["haze"]["bias"], model["haze"]["weights"])
    print(f"Fitted on the dev set and every training view: {', '.join(sorted(refit))} (the dark model on "
          "lines of a dark sky, the haze model on lines placed in haze)" +
          ("; the others are the build's" if kept else "") + ":\n")
    print(f"  p.confidence.calibrated = true;\n  p.confidence.bias = {bias:.4f};")
    print("  p.confidence.weights = {" + ", ".join(f"{w:.4f}" for w in weights) + "};")
    print(f"  p.confidence.dark = ConfidenceModel{{{dark_bias:.4f}, {{" +
          ", ".join(f"{w:.4f}" for w in dark_weights) + "}};")
    print(f"  p.confidence.haze = ConfidenceModel{{{haze_bias:.4f}, {{" +
          ", ".join(f"{w:.4f}" for w in haze_weights) + "}};\n")
    print(f"  ({len(samples)} daylight lines, {len(dark_samples)} of a dark sky, {len(haze_samples)} placed in haze)\n")
    global DARK_MODEL, HAZE_MODEL
    DARK_MODEL = (dark_bias, dark_weights)
    HAZE_MODEL = (haze_bias, haze_weights)
    table(sets, bias, weights)

    print("\nReliability of the fitted model (fraction of lines that pass, by confidence):\n")
    print("| set | 0-0.2 | 0.2-0.4 | 0.4-0.6 | 0.6-0.8 | 0.8-1 |\n|---|---|---|---|---|---|")
    for name, lines in sets:
        reliability(name, lines, bias, weights)

    if "dark" in refit:
        print("\nThe dark model, each thermal set held out (fitted on the lines of a dark sky of the others):\n")
        dark_names = {name for name, _, _ in DARK_SETS}
        first = True
        for name, lines in sets:
            if name not in dark_names:
                continue
            rest = [(x, y) for other, ls in sets if other != name for _, x, y, _ in ls if x[SKY_DARKER]]
            DARK_MODEL = fit(rest, DARK_FITTED, dark_fixed)
            table([(name + " (held out)", lines)], bias, weights, header=first)
            first = False
        DARK_MODEL = (dark_bias, dark_weights)

    dev_lines = sets[0][1]
    renders = [(x, y) for _, lines in sets[1:] for _, x, y, _ in lines if not x[SKY_DARKER] and not x.haze]
    for train, test in (({"a", "b", "c"}, {"d", "da", "e"}), ({"d", "da", "e"}, {"a", "b", "c"})):
        if "daylight" not in refit:
            break
        tr = [(x, y) for f, x, y, _ in dev_lines if flight(f) in train] + renders
        b, w = fit(tr)
        held = [l for l in dev_lines if flight(l[0]) in test]
        print(f"\nFlight-disjoint: fitted on flights {'/'.join(sorted(train))} + renders, "
              f"scored on {'/'.join(sorted(test))}:\n")
        table([("dev " + "/".join(sorted(test)), held)], b, w)

    if model and model.get("calibrated"):
        built_dark = (model["dark"]["bias"], model["dark"]["weights"]) if "dark" in model else ()
        built_haze = (model["haze"]["bias"], model["haze"]["weights"]) if "haze" in model else ()
        worst = max((abs(predict(model["bias"], model["weights"], x, built_dark, built_haze) - c)
                     for _, lines in sets for _, x, _, c in lines), default=0.0)
        print(f"\nThe build's model against this script's features: max |Δp| = {worst:.2e}")


if __name__ == "__main__":
    main()
