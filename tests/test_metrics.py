"""The experiment metrics on hand-made numbers."""
import numpy as np
import pandas as pd
import pytest

from analysis.metrics import aggregate, discounted_returns, mean_ci, r_squared


def test_mean_ci_matches_the_t_interval():
    m, lo, hi = mean_ci([0.8, 0.9, 1.0])
    # mean 0.9, s = 0.1, t(0.975, 2) = 4.3027: half width 4.3027 * 0.1 / sqrt(3)
    assert m == pytest.approx(0.9)
    assert hi - m == pytest.approx(4.302653 * 0.1 / np.sqrt(3), rel=1e-5)
    assert m - lo == pytest.approx(hi - m)


def test_mean_ci_edge_cases():
    assert mean_ci([0.7]) == (0.7, 0.7, 0.7)
    assert all(np.isnan(mean_ci([])))
    assert mean_ci([1.0, np.nan, 1.0]) == (1.0, 1.0, 1.0)  # no spread, NaN ignored


def test_aggregate_one_row_per_group():
    frame = pd.DataFrame({"algo": ["ddqn"] * 3 + ["dqn"] * 2, "robots": [8] * 5,
                          "success": [0.8, 0.9, 1.0, 0.5, 0.7]})
    out = aggregate(frame, ["algo", "robots"], "success")
    assert list(out["algo"]) == ["ddqn", "dqn"] and list(out["n"]) == [3, 2]
    np.testing.assert_allclose(out["mean"], [0.9, 0.6])
    assert (out["ci_low"] < out["mean"]).all() and (out["ci_high"] > out["mean"]).all()


def test_r_squared_eq_19():
    y = np.array([1.0, 2.0, 3.0, 4.0])
    assert r_squared(y, y) == 1.0
    assert r_squared(y, np.full(4, y.mean())) == 0.0          # predicting the mean explains nothing
    assert r_squared(y, y + 1.0) == pytest.approx(1 - 4 / 5)  # SSE 4, SST 5
    assert np.isnan(r_squared(np.ones(3), np.ones(3)))
    with pytest.raises(ValueError):
        r_squared(y, y[:3])


def test_discounted_returns():
    np.testing.assert_allclose(discounted_returns([1.0, 0.0, 2.0], 0.5), [1 + 0.25 * 2, 1.0, 2.0])
    assert discounted_returns([], 0.9).shape == (0,)


def test_completion_over_bound_is_the_fleets_last_delivery_over_its_slowest_free_flow_task():
    from agents.training.evaluation import completion_over_bound
    from networks.layout import load_layout
    layout = load_layout("paper")   # 1 m/s, 10-s dwells at K and M
    records = pd.DataFrame({
        "controller": ["a"] * 4 + ["b"] * 2,
        "seed": [1, 1, 2, 2, 1, 1],
        "task_distance": [100.0, 200.0, 300.0, 50.0, 100.0, 200.0],
        "completion_time": [150.0, 242.0, 320.0, 90.0, 130.0, float("nan")],
        "success": [True, True, True, True, True, False],
    })
    ratio = completion_over_bound(records, layout)
    # a: seed 1 242 / (200 + 20), seed 2 320 / (300 + 20); b's only episode has an undelivered robot
    assert ratio["a"] == pytest.approx((242 / 220 + 320 / 320) / 2)
    assert "b" not in ratio or pd.isna(ratio["b"])
