import math

import numpy as np
import pytest

import skyguide


def same(a, b):
    """Equal as JSON documents, bit for bit (NaN == NaN), the wall-clock figure aside."""
    a = {k: v for k, v in a.items() if k != "real_time_factor"}
    b = {k: v for k, v in b.items() if k != "real_time_factor"}
    return a == b


def test_a_mission_gives_world_json_bit_for_bit(cli_json):
    r = skyguide.Mission("narrow_gap.ron", law="rgc", seed=3).run()
    code, doc = cli_json("world", "narrow_gap.ron", "--controller", "rgc", "--seed", "3", "--json", "--no-rrd")
    assert code == 0 and r["reached_goal"]
    assert same(r, doc)


def test_stepping_tick_by_tick_is_the_same_mission():
    ran = skyguide.Mission("narrow_gap", law="apf", seed=2).run()
    m = skyguide.Mission("narrow_gap", law="apf", seed=2, keep_samples=True)
    ticks = 0
    while m.step(1):
        ticks += 1
        if ticks == 500:
            s = m.state
            assert s["tick"] == 500
            assert s["positions"].shape == (5, 3) and s["measured"].shape == (5, 2)
            assert s["slots"].shape == (5, 2) and s["ugv_positions"].shape == (1, 2)
            assert s["positions"][:, 2].min() > 1.0  # flying
    assert m.done and m.stop_reason == "goal reached"
    assert same(m.result, ran)
    ts = m.timeseries()
    assert len(ts) > 100 and {"t", "leader_x", "uav4_y", "slot0_x"} <= set(ts.columns)
    assert ts["t"].is_monotonic_increasing
    # the time series is the mission's: its slot errors after acquisition give its GMAE
    after = ts[ts["after_acquisition"]]
    ex = np.mean([np.abs(after[f"uav{i}_x"] - after[f"slot{i}_x"]).mean() for i in range(5)])
    assert ex == pytest.approx(ran["gmae_x"], rel=0.05)


def test_an_unknown_law_is_refused():
    with pytest.raises(ValueError, match="unknown formation law"):
        skyguide.Mission("narrow_gap", law="nope")
