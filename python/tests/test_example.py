import pathlib
import runpy


def test_the_cross_entropy_example_improves_its_policy():
    path = pathlib.Path(__file__).resolve().parents[1] / "examples" / "cem_slot_gains.py"
    mod = runpy.run_path(str(path))
    (before, gx, gy), (after, hx, hy) = mod["main"](
        ["--iterations", "3", "--population", "6", "--steps", "400"])
    assert after < 0.8 * before, (before, after)  # the score it searched on
    # and the whole mission's GMAE, which it never saw
    assert hx < 0.5 * gx and hy < 0.5 * gy, ((gx, gy), (hx, hy))
