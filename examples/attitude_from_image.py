"""Roll and pitch from one image with the Python module:

    PYTHONPATH=build/python python3 examples/attitude_from_image.py [IMAGE.png]

Without an image it draws a level horizon seen at a roll of 8° (sky above a tilted line through
the image centre, textured ground below) and checks the result against it.
"""
import sys

import numpy as np

import horizon


def synthetic_frame(roll_deg, width=480, height=300):
    """BGR image of a horizon through the principal point at roll_deg (pitch 0, pinhole)."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    cx, cy = (width - 1) / 2, (height - 1) / 2
    # roll > 0 (right wing down) turns the horizon counter-clockwise in the image (y down).
    ground = (y - cy) > -np.tan(np.radians(roll_deg)) * (x - cx)
    rng = np.random.default_rng(1)
    img = np.empty((height, width, 3), np.uint8)
    sky = np.array([230, 205, 185], np.float64) - 20 * (1 - y[..., None] / height)
    soil = np.array([60, 95, 80], np.float64) + rng.normal(0, 12, (height, width, 1))
    img[:] = np.clip(np.where(ground[..., None], soil, sky), 0, 255).astype(np.uint8)
    return img


def main():
    pipeline = horizon.Pipeline(method="ghld", preset="default", hfov_deg=73.3)
    if len(sys.argv) > 1:
        import cv2  # only to read a file; the module itself takes numpy arrays

        image = cv2.imread(sys.argv[1], cv2.IMREAD_COLOR)
        if image is None:
            sys.exit(f"{sys.argv[1]}: cannot read the image")
        truth = None
    else:
        truth = 8.0
        image = synthetic_frame(truth)
    r = pipeline.process(image)
    if not r["has_horizon"]:
        print(f"no horizon: {r['reason']} ({r['reason_code']})")
        return 1
    print(f"roll {r['roll_deg']:.2f}°  pitch {r['pitch_deg']:.2f}°  confidence {r['confidence']:.2f}")
    if truth is None:
        return 0
    ok = abs(r["roll_deg"] - truth) < 0.5 and abs(r["pitch_deg"]) < 0.5
    print(f"drawn: roll {truth:.2f}°  pitch 0.00°  {'ok' if ok else 'OFF'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
