"""`tensorboard: true` (the `tensorboard` extra): a tiny training writes an event file whose
scalars are the run's own metrics.csv and eval.csv values."""
import pandas as pd
import pytest

from agents import train

event_accumulator = pytest.importorskip(
    "tensorboard.backend.event_processing.event_accumulator",
    reason="tensorboard is not installed (pip install -e '.[tensorboard]')")


def test_tensorboard_scalars_match_the_run_logs(tmp_path):
    out = tmp_path / "run"
    code = train.main(["--layout", "tiny", "--robots", "1", "--episodes", "2", "--quiet", "--out", str(out),
                       "--set", "tensorboard=true", "--set", "eval_every=2", "--set", "eval_episodes=1"])
    assert code == 0
    events = list((out / "tensorboard").glob("events.out.tfevents.*"))
    assert len(events) == 1, events
    acc = event_accumulator.EventAccumulator(str(events[0]))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {"train/success_rate", "train/reward_per_step", "train/idle_time", "train/transitions_per_s",
            "eval/success_rate", "eval/reward_per_step", "eval/idle_time"} <= tags, tags
    metrics = pd.read_csv(out / "metrics.csv")
    for key in ("success_rate", "reward_per_step", "idle_time"):
        written = acc.Scalars(f"train/{key}")
        assert [e.step for e in written] == [1, 2]
        assert [e.value for e in written] == pytest.approx(list(metrics[key]), rel=1e-5, abs=1e-6)
    evals = pd.read_csv(out / "eval.csv")
    written = acc.Scalars("eval/success_rate")
    assert [e.step for e in written] == list(evals["episode"]) == [2]
    assert written[0].value == pytest.approx(evals["success_rate"].iloc[0])
