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


def test_a_featureless_frame_has_no_horizon_and_says_why():
    r = horizon.Pipeline().process(np.full((120, 160, 3), 128, np.uint8))
    assert not r["has_horizon"]
    assert r["roll_deg"] is None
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


def test_bad_input_raises_value_error_naming_it():
    with pytest.raises(ValueError, match="H × W × 3"):
        horizon.Pipeline().process(np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match="method 'magic'"):
        horizon.Pipeline(method="magic")


def test_tracker_holds_through_a_short_gap():
    t = horizon.Tracker()
    outs = [t.update(i / 30, None if 10 <= i < 12 else (5.0, -2.0)) for i in range(20)]
    assert all(o["has_attitude"] for o in outs[:10])
    assert abs(outs[-1]["roll_deg"] - 5.0) < 0.5
