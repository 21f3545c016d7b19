import numpy as np

import skyguide

TIMINGS = {"plan_time_ms", "stages_ms", "distance_field_ms"}


def strip_timings(v):
    if isinstance(v, dict):
        return {k: strip_timings(x) for k, x in v.items() if k not in TIMINGS}
    if isinstance(v, list):
        return [strip_timings(x) for x in v]
    return v


def test_plan_gives_the_numbers_of_plan_json_and_its_arrays(cli_json):
    p = skyguide.plan("narrow_gap.ron")
    code, doc = cli_json("plan", "narrow_gap.ron", "--json")
    assert code == 0
    assert strip_timings(p["report"]) == strip_timings(doc)
    for name in ("proposed", "astar", "theta_star"):
        path = p["paths"][name]
        assert path.shape[1] == 2 and len(path) >= 2
        assert np.allclose(path[0], p["start"]) and np.allclose(path[-1], p["goal"])
        assert p["trajectories"][name]["xy"].shape[1] == 2
    ny, nx = p["occupied"].shape
    assert (nx, ny) == tuple(doc["map_cells"])
    assert p["f_o"].shape == (ny, nx) and p["corridor"].shape == (ny, nx)
    assert p["corridor"].sum() == doc["methods"][0]["corridor_cells"]
    # every W_fin point lies inside the corridor R_s
    cell = p["cell_m"]
    for x, y in p["w_fin_raw"]:
        assert p["corridor"][int(y // cell), int(x // cell)]
    assert len(p["w_ini"]) == doc["proposed_waypoints"][0]
