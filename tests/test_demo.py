"""The demo and the evaluation command on a real (briefly trained) policy."""
import pandas as pd

from agents import demo, evaluate, train


def test_demo_and_evaluate_run_a_trained_policy(tmp_path, capsys):
    run = tmp_path / "run"
    assert train.main(["--layout", "tiny", "--robots", "2", "--episodes", "2", "--out", str(run), "--quiet",
                       "--set", "learning_starts=100", "--set", "eval_every=0"]) == 0
    out = tmp_path / "demo"
    assert demo.main(["--checkpoint", str(run / "policy.pt"), "--layout", "tiny", "--robots", "2",
                      "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "Table 3" in printed and "tracking" in printed
    t3 = pd.read_csv(out / "table3.csv")
    assert list(t3["controller"]) == ["ddqn (trained)", "tracking"]
    assert {"completion_time_s", "accumulated_idle_time_s", "success_rate"} <= set(t3.columns)
    assert (out / "paths.png").stat().st_size > 0
    assert len(pd.read_csv(out / "episodes.csv")) == 4  # 2 robots x 2 controllers

    csv = tmp_path / "eval.csv"
    assert evaluate.main(["--checkpoint", str(run / "policy.pt"), "--episodes", "2", "--baseline", "tracking",
                          "--out", str(csv)]) == 0
    records = pd.read_csv(csv)
    assert set(records["controller"]) == {"ddqn", "tracking"}
    assert records.groupby("controller")["seed"].apply(set).map(sorted).tolist() == [[2_000_000_000, 2_000_000_001]] * 2


def test_demo_without_a_policy_says_how_to_get_one(tmp_path, capsys):
    assert demo.main(["--checkpoint", str(tmp_path / "none.pt"), "--out", str(tmp_path / "demo")]) == 2
    err = capsys.readouterr().err.strip()
    assert "make pretrained" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "demo").exists()


def test_animate_writes_a_gif_of_an_episode(tmp_path):
    from PIL import Image

    from agents import animate
    out = tmp_path / "episode.gif"
    assert animate.main(["--controller", "tracking", "--layout", "tiny", "--robots", "2", "--every", "10",
                         "--out", str(out)]) == 0
    gif = Image.open(out)
    assert gif.n_frames >= 3 and gif.size[0] > 100


def test_animate_a_folder_without_a_policy_is_one_line(tmp_path, capsys):
    from agents import animate
    assert animate.main(["--run", str(tmp_path), "--out", str(tmp_path / "x.gif")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "best_policy.pt" in err and "\n" not in err
    assert not (tmp_path / "x.gif").exists()
