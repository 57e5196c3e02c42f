"""The Python module on drawn frames: attitude, abstention with a reason, errors, the tracker."""
import importlib.util
import pathlib

import numpy as np
import pytest

import horizon

_example = pathlib.Path(__file__).resolve().parents[2] / "examples" / "attitude_from_image.py"
_spec = importlib.util.spec_from_file_location("attitude_example", _example)
example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)


@pytest.mark.parametrize("roll", [-25.0, 0.0, 14.0])
def test_roll_of_a_drawn_horizon(roll):
    r = horizon.Pipeline().process(example.synthetic_frame(roll))
    assert r["has_horizon"], r["reason"]
    assert abs(r["roll_deg"] - roll) < 0.5
    assert abs(r["pitch_deg"]) < 0.5
    assert 0.0 <= r["confidence"] <= 1.0
    # The detector's own 1σ: positive, and small on a clean drawn edge.
    assert 0.0 < r["roll_sigma_deg"] < 0.5
    assert 0.0 < r["pitch_sigma_deg"] < 0.5


def test_a_featureless_frame_has_no_horizon_and_says_why():
    r = horizon.Pipeline().process(np.full((120, 160, 3), 128, np.uint8))
    assert not r["has_horizon"]
    assert r["roll_deg"] is None
    assert r["roll_sigma_deg"] is None
    assert r["reason"] and r["reason_code"] != "none"


def test_a_line_under_min_confidence_is_a_candidate():
    frame = example.synthetic_frame(10.0)
    assert horizon.Pipeline().process(frame)["candidate"] is None
    r = horizon.Pipeline(min_confidence=1.0).process(frame)
    assert not r["has_horizon"]
    assert r["reason_code"] == "low_confidence"
    c = r["candidate"]
    assert abs(c["roll_deg"] - 10.0) < 0.5
    assert c["confidence"] < 1.0
    with pytest.raises(ValueError, match="min_confidence"):
        horizon.Pipeline(min_confidence=1.5)


def test_a_thermal_cameras_cold_sky_is_the_dark_side():
    # A cold sky over warm ground, as a white-hot thermal camera shows it.
    frame = 255 - example.synthetic_frame(12.0)
    r = horizon.Pipeline(sky_polarity="dark").process(frame)
    assert r["has_horizon"], r["reason"]
    assert abs(r["roll_deg"] - 12.0) < 0.5
    r = horizon.Pipeline(sky_polarity="bright").process(frame)
    assert not (r["has_horizon"] and abs(r["roll_deg"] - 12.0) < 0.5)
    with pytest.raises(ValueError, match="sky_polarity 'infrared'"):
        horizon.Pipeline(sky_polarity="infrared")
    # The camera's band says the same where the polarity is left to the detector.
    r = horizon.Pipeline(spectral_band="thermal").process(frame)
    assert r["has_horizon"], r["reason"]
    assert abs(r["roll_deg"] - 12.0) < 0.5
    r = horizon.Pipeline(spectral_band="visible").process(frame)
    assert not (r["has_horizon"] and abs(r["roll_deg"] - 12.0) < 0.5)
    with pytest.raises(ValueError, match="spectral_band 'lwir'"):
        horizon.Pipeline(spectral_band="lwir")


def test_a_16_bit_grey_frame_is_read_as_a_thermal_cameras():
    # Radiometric counts of a cold sky over warm ground: white-hot, as a thermal core gives them.
    grey = (255 - example.synthetic_frame(12.0)).mean(axis=2)
    counts = (21000 + 12 * grey).astype(np.uint16)
    r = horizon.Pipeline().process(counts)
    assert r["has_horizon"], r["reason"]
    assert abs(r["roll_deg"] - 12.0) < 0.5
    # A band given outweighs what the format tells.
    r = horizon.Pipeline(spectral_band="visible").process(counts)
    assert not (r["has_horizon"] and abs(r["roll_deg"] - 12.0) < 0.5)
    with pytest.raises(ValueError, match="uint16"):
        horizon.Pipeline().process(np.zeros((12, 16, 3), np.uint16))


def test_bad_input_raises_value_error_naming_it():
    with pytest.raises(ValueError, match="H × W × 3"):
        horizon.Pipeline().process(np.zeros((10, 10, 4), np.uint8))
    with pytest.raises(ValueError, match="uint8"):
        horizon.Pipeline().process(np.zeros((120, 160, 3), np.float64))
    with pytest.raises(ValueError, match="method 'magic'"):
        horizon.Pipeline(method="magic")


def test_tracker_holds_through_a_short_gap():
    t = horizon.Tracker()
    outs = [t.update(i / 30, None if 10 <= i < 12 else (5.0, -2.0)) for i in range(20)]
    assert all(o["has_attitude"] for o in outs[:10])
    assert abs(outs[-1]["roll_deg"] - 5.0) < 0.5


def test_tracker_learns_the_noise_and_reports_its_sigma():
    rng = np.random.default_rng(3)
    t = horizon.Tracker()
    outs = [t.update(i / 30, (10 * np.sin(i / 30) + rng.normal(0, 0.4), 2 + rng.normal(0, 0.4))) for i in range(150)]
    last = outs[-1]
    assert last["roll_meas_sigma_deg"] == pytest.approx(0.4, abs=0.1)
    assert last["pitch_meas_sigma_deg"] == pytest.approx(0.4, abs=0.1)
    assert 0 < last["roll_sigma_deg"] < last["roll_meas_sigma_deg"]  # the filter averages the noise down


def test_grey_arrays_and_attributes():
    bgr = example.synthetic_frame(12.0)
    grey = bgr.mean(axis=2).astype(np.uint8)
    p = horizon.Pipeline()
    a = p.process(np.repeat(grey[..., None], 3, axis=2))
    b = p.process(grey)
    assert a.has_horizon and b.has_horizon
    assert b.roll_deg == pytest.approx(a.roll_deg, abs=1e-9)
    assert b["pitch_deg"] == b.pitch_deg
    assert len(b.line) == 3 and "roll" in repr(b)
    # A view into a larger array (not C-contiguous) is converted, not refused.
    wide = np.zeros((300, 960, 3), np.uint8)
    wide[:, ::2] = bgr
    assert p.process(wide[:, ::2]).roll_deg == pytest.approx(p.process(bgr).roll_deg, abs=1e-9)


def test_tracker_takes_results_and_fuses_a_gyro_through_a_gap():
    rate = np.radians(20.0)  # roll rate about body x during a gap without horizons

    def run(with_gyro):
        t = horizon.Tracker()
        out = None
        for i in range(40):  # measurements for 1 s, then a gap of 9 frames
            ts = i / 30
            meas = (0.0, 0.0) if i < 30 else None
            gyro = None
            if with_gyro:
                gx = rate if i >= 30 else 0.0
                gyro = [(ts - 1 / 30 + k / 300, gx, 0.0, 0.0) for k in range(1, 11)]
            out = t.update(ts, meas, gyro=gyro)
        return out["roll_deg"]

    assert run(False) is None  # without a gyro a gap has no attitude
    assert run(True) == pytest.approx(20.0 * 10 / 30, abs=1.5)
    r = horizon.Pipeline().process(example.synthetic_frame(5.0))
    assert horizon.Tracker().update(0.0, r)["roll_deg"] == pytest.approx(r.roll_deg, abs=1e-6)


def test_heading_of_a_rendered_sky_mosaic(tmp_path):
    import csv
    import os
    import subprocess

    import matplotlib.image

    cli = os.environ.get("HORIZON_CLI")
    if not cli:
        pytest.skip("HORIZON_CLI (the horizon binary, to render a sky) is not set")
    subprocess.run([cli, "simulate", str(tmp_path / "sky"), "--sky", "--mosaic", "--frames", "3"], check=True,
                   stdout=subprocess.DEVNULL)
    batch = list(csv.DictReader(open(tmp_path / "sky" / "batch.csv")))
    truth = list(csv.DictReader(open(tmp_path / "sky" / "truth.csv")))
    for b, t in zip(batch, truth):
        mosaic = (matplotlib.image.imread(tmp_path / "sky" / b["mosaic"]) * 255 + 0.5).astype(np.uint8)
        h = horizon.heading(mosaic, b["time_utc"], float(b["lat_deg"]), float(b["lon_deg"]),
                            roll_deg=float(b["roll_deg"]), pitch_deg=float(b["pitch_deg"]),
                            camera=str(tmp_path / "sky" / "camera.yaml"))
        assert h["has_heading"], h["reason"]
        err = (h["heading_deg"] - float(t["heading_deg"]) + 180) % 360 - 180
        assert abs(err) < 1.0, (h, t)
        assert 0.0 < h["heading_sigma_deg"] < 1.0, h
        assert h["reason_code"] == ""
        assert abs(h["sun_elevation_deg"] - float(t["sun_elevation_deg"])) < 0.1
    with pytest.raises(ValueError, match="mosaic"):
        horizon.heading(np.zeros((8, 8, 3), np.uint8), "2026-06-21T10:00:00Z", 0.0, 0.0)


def test_the_altitude_corrects_the_dip():
    frame = example.synthetic_frame(0.0)
    level = horizon.Pipeline().process(frame)
    high = horizon.Pipeline(altitude_m=1000.0).process(frame)
    assert level.dip_deg == 0.0
    assert 0.9 < high.dip_deg < 1.1  # acos(R' / (R' + h)) at 1000 m, refraction 0.13
    # The line sits the dip below the horizontal: told the height, the nose reads that much lower
    # (within a tenth of a degree: a line fitted across the frame is a chord of the dipped cone).
    assert high.pitch_deg == pytest.approx(level.pitch_deg - high.dip_deg, abs=0.1)
    with pytest.raises(ValueError, match="altitude"):
        horizon.Pipeline(altitude_m=float("nan"))


def test_a_straight_line_has_border_points_and_no_curve():
    r = horizon.Pipeline().process(example.synthetic_frame(8.0))
    assert r.has_horizon
    assert r.horizon_px == []
    (x1, y1), (x2, y2) = r.p1, r.p2
    a, b, c = r.line
    assert abs(a * x1 + b * y1 + c) < 1e-6 and abs(a * x2 + b * y2 + c) < 1e-6
    assert horizon.Pipeline().process(np.full((120, 160, 3), 128, np.uint8)).p1 is None


def test_a_fisheyes_thin_sky_at_the_rim_and_its_curve(tmp_path):
    import csv
    import os
    import subprocess

    import matplotlib.image

    cli = os.environ.get("HORIZON_CLI")
    if not cli:
        pytest.skip("HORIZON_CLI (the horizon binary, to render fisheye frames) is not set")
    d = tmp_path / "fisheye"
    subprocess.run([cli, "simulate", str(d), "--frames", "12", "--seed", "1081", "--lens", "fisheye", "--hfov", "140",
                    "--thin-sky"], check=True, stdout=subprocess.DEVNULL)
    truth = list(csv.DictReader(open(d / "truth.csv")))
    for rectify in (True, False):
        pipeline = horizon.Pipeline(camera=str(d / "camera.yaml"), rectify=rectify)
        right = 0
        for t in truth:
            rgb = matplotlib.image.imread(d / "images" / t["filename"])
            r = pipeline.process((rgb[..., 2::-1] * 255 + 0.5).astype(np.uint8))
            if not r.has_horizon:
                continue
            # The horizon through the lens is a curve from border to border; p1 and p2 are its ends.
            assert len(r.horizon_px) >= 2
            assert r.p1 == pytest.approx(r.horizon_px[0]) and r.p2 == pytest.approx(r.horizon_px[-1])
            right += abs((r.roll_deg - float(t["roll_deg"]) + 180) % 360 - 180) < 1.0
        assert right >= 7, f"rectify={rectify}: {right} of 12 within 1° of roll"
