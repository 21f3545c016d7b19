import numpy as np

import skyguide


def slot_tracking(followers, ref):
    """Fly the slot's velocity plus a pull towards the slot."""
    return ref["slot_velocities"] + 1.0 * (ref["slots"] - followers)


def test_a_python_law_flies_narrow_gap_to_the_goal():
    skyguide.register_law("py_slots", slot_tracking)
    assert "py_slots" in skyguide.laws()
    r = skyguide.Mission("narrow_gap", law="py_slots", seed=1).run()
    assert r["reached_goal"], r["failure"]
    assert r["collisions"] == 0 and r["controller"] == "py_slots"
    assert r["gmae_x"] < 1.0 and r["gmae_y"] < 1.0


def test_a_law_class_is_built_per_mission_with_its_context():
    built = []

    class Damped:
        def __init__(self, ctx):
            built.append(ctx)
            self.k = 0.8

        def __call__(self, followers, ref):
            return [tuple(v + self.k * (s - p)) for v, s, p in
                    zip(ref["slot_velocities"], ref["slots"], followers)]

    skyguide.register_law("py_damped", Damped)
    m = skyguide.Mission("narrow_gap", law="py_damped", seed=1)
    assert m.step(2000)
    assert len(built) == 1 and built[0]["followers"] == 5 and built[0]["slots"].shape == (5, 2)
    assert built[0]["u_max"] == 7.0


def test_a_failing_law_ends_the_mission_with_its_error():
    def broken(followers, ref):
        raise RuntimeError("no idea")

    def short(followers, ref):
        return np.zeros((2, 2))

    skyguide.register_law("py_broken", broken)
    skyguide.register_law("py_short", short)
    r = skyguide.Mission("narrow_gap", law="py_broken").run()
    assert not r["reached_goal"] and "no idea" in r["failure"]
    r = skyguide.Mission("narrow_gap", law="py_short").run()
    assert "returned 2 commands for 5 followers" in r["failure"]
    import pytest
    with pytest.raises(ValueError, match="built-in"):
        skyguide.register_law("rgc", slot_tracking)
