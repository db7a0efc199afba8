"""End to end on SUMO: the command line trains, resumes and evaluates (slow: needs SUMO)."""

import json

import pytest

from dle_sumo.cli import main

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("agent", ["dle", "gm"])
def test_cli_train_resume_evaluate(tmp_path, capsys, agent):
    run = tmp_path / agent
    args = ["train", "--agent", agent, "--regions", "merge_1,merge_2", "--steps", "300"]
    args += ["--out", str(run), "--eval-every", "200", "--eval-episodes", "1", "--no-progress"]
    assert main(args) == 0
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0  # finished: no-op
    rows = (run / "metrics.jsonl").read_text().splitlines()
    assert json.loads(rows[-1])["step"] == 300
    capsys.readouterr()
    assert main(["evaluate", str(run), "--regions", "merge_2", "--episodes", "2"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["regions"]["merge_2"]["episodes"] == 2
    assert (
        main(["train", "--agent", agent, "--regions", "merge_1", "--steps", "9", "--out", str(run)])
        == 2
    )  # already holds a run: one-line error


def test_resume_on_sumo_gives_the_same_weights(tmp_path):
    import torch

    from dle_sumo.agents.checkpoint import load
    from dle_sumo.agents.config import AgentConfig
    from dle_sumo.experiments.train import TrainConfig, train

    def cfg(name):
        return TrainConfig(
            agent="lm",
            regions=("merge_1",),
            steps=400,
            out=str(tmp_path / name),
            seed=1,
            eval_every=1000,
            eval_episodes=1,
            checkpoint_every=150,
            progress=False,
            agent_config=AgentConfig(learning_starts=100, batch_size=16),
        )

    train(cfg("full"))
    train(cfg("cut"), stop_after_steps=150)
    train(cfg("cut"), resume=True)  # a fresh env, as after a restart
    a = load(tmp_path / "full" / "model.pt")["policy"]["policy"]
    b = load(tmp_path / "cut" / "model.pt")["policy"]["policy"]
    assert all(torch.equal(a[k], b[k]) for k in a)
