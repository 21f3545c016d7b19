import math

import pandas as pd

import skyguide


def test_montecarlo_returns_the_rows_of_the_cli(cli, tmp_path):
    df = skyguide.montecarlo("narrow_gap.ron", runs=3, laws=["rgc", "apf"], jobs=2, seed=7)
    assert isinstance(df, pd.DataFrame)
    assert list(df["run"]) == [0, 0, 1, 1, 2, 2]
    assert list(df["controller"]) == ["rgc", "apf"] * 3
    code, out, err = cli("montecarlo", "narrow_gap.ron", "--runs", "3", "--controller", "rgc,apf",
                         "--seed", "7", "--jobs", "2", "--out", str(tmp_path))
    assert code == 0, err
    csv = pd.read_csv(tmp_path / "runs.csv", keep_default_na=False, na_values=["NaN"])
    csv = csv.sort_values(["run", "controller"], key=lambda c: c.map({"rgc": 0, "apf": 1}) if c.name == "controller" else c)
    csv = csv.reset_index(drop=True)
    assert list(csv.columns) == list(df.columns)
    for col in df.columns:
        for a, b in zip(df[col], csv[col]):
            if isinstance(a, float) and math.isnan(a):
                assert math.isnan(b), col
            else:
                assert a == b, (col, a, b)
    assert df["reached_goal"].all()
