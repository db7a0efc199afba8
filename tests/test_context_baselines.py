"""The context baselines (agents/context.py): LM_oracle is told its training region as a
one-hot (zeros elsewhere) and learns region-dependent values from it; the latent oracle is
told a region's true behaviour probabilities (info["latent"]), on any region; LM_hist acts
and learns on the same stack of its last k observations; all train, save, resume exactly
and evaluate; the hidden-style study's registry holds them beside Table II's policies."""

import numpy as np
import pytest
import torch
from fakes import FakeDLEEnv, random_obs

from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.context import (
    LATENT_KINDS,
    HistoryAgent,
    LatentOracleAgent,
    OracleAgent,
    with_context,
)
from dle_sumo.agents.factory import AGENTS, make_agent
from dle_sumo.agents.obs import to_torch
from dle_sumo.errors import DLEError
from dle_sumo.experiments.evaluate import evaluate
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.models.qnet import CONTEXT_KEY
from dle_sumo.regions.behaviours import BEHAVIOURS

torch.set_num_threads(1)
REGIONS = ["fake_1", "fake_2"]


class SteppedEnv(FakeDLEEnv):
    """The fake env with the real env's ``info["step"]`` (decisions this episode) and
    ``info["latent"]`` (fake_k: a pull_out probability of k / 4)."""

    def _info(self, *args, **kwargs):
        latent = {"pull_out": int(self.region[-1]) / 4, "cut_in": 0.0}
        return {**super()._info(*args, **kwargs), "step": self.t, "latent": latent}


def marked(rng, mark: float) -> dict:
    """A random observation whose ego's first feature is ``mark`` (to tell frames apart)."""
    obs = random_obs(rng, False)
    obs["vehicles"][0, 0] = mark
    return obs


def small(**fields) -> AgentConfig:
    return AgentConfig(buffer_size=500, batch_size=16, learning_starts=0, **fields)


def test_the_oracle_reads_its_training_regions_one_hot_and_zeros_elsewhere():
    agent = make_agent("oracle", small(), REGIONS)
    assert isinstance(agent, OracleAgent)
    assert agent.one_hot("fake_1").tolist() == [1.0, 0.0]
    assert agent.one_hot("fake_2").tolist() == [0.0, 1.0]
    assert agent.one_hot("held_out").tolist() == [0.0, 0.0]
    # a region given as a folder is known by its id (info["region"]) from its first episode
    folder = make_agent("oracle", small(), ["/regions/a", "/regions/b"])
    assert isinstance(folder, OracleAgent)
    obs = random_obs(np.random.default_rng(0), False)
    folder.begin_episode(obs, {"region": "b_id"}, "/regions/b")
    assert folder.one_hot("b_id").tolist() == [0.0, 1.0]
    assert folder.learner.buffer.obs[CONTEXT_KEY][0].tolist() == [0.0, 1.0]  # stored with s
    net = agent.learner.net
    inputs = [
        to_torch(with_context(obs, agent.one_hot(r)), agent.device, single=True)
        for r in ("fake_1", "fake_2")
    ]
    assert not torch.equal(net.encode(inputs[0])[0], net.encode(inputs[1])[0])


def test_the_oracle_learns_values_that_differ_by_region_alone():
    """One observation, one action, one-step episodes paying 1 in fake_1 and 0 in fake_2:
    only the one-hot tells them apart, and the learned Q-values follow it."""
    torch.manual_seed(0)
    agent = make_agent("oracle", small(lr=3e-3), REGIONS)
    rng = np.random.default_rng(0)
    obs = random_obs(rng, False)
    for i in range(64):
        region = REGIONS[i % 2]
        info = {"region": region, "step": 0}
        agent.begin_episode(obs, info, region)
        agent.store(0, 1.0 if region == "fake_1" else 0.0, True, obs)
    for _ in range(150):
        agent.update(rng, 0.0)
    net = agent.learner.net
    with torch.no_grad():
        q = [
            float(net(to_torch(with_context(obs, agent.one_hot(r)), agent.device, True))[0, 0])
            for r in ("fake_1", "fake_2")
        ]
    assert q[0] == pytest.approx(1.0, abs=0.25) and q[1] == pytest.approx(0.0, abs=0.25)


def test_the_latent_oracle_is_told_the_true_parameter_on_a_region_it_never_trained_on():
    """Its context is info["latent"] (a kind of LATENT_KINDS each, in order), not a one-hot:
    on a held-out region it is told as much as on a training one, and what it is told
    changes its values; the same slot layout as LM_oracle's, one entry per kind."""
    agent = make_agent("latent_oracle", small(), REGIONS)
    assert isinstance(agent, LatentOracleAgent) and isinstance(agent, OracleAgent)
    obs = random_obs(np.random.default_rng(4), False)
    latent = {"pull_out": 0.9, "cut_in": 0.0, "tailgate": 0.0}  # tailgate: not a kind it reads
    held = {"region": "held_out", "step": 0, "latent": latent}
    assert agent.context(held).tolist() == pytest.approx([0.9, 0.0])
    assert set(LATENT_KINDS) <= set(BEHAVIOURS)
    with pytest.raises(DLEError, match="declares \\['tailgate'\\]"):  # it would be told nothing
        agent.context({**held, "latent": {**latent, "tailgate": 0.4}})
    assert agent.act(obs, held, 0.0, None) in range(5)
    net = agent.learner.net
    told, untold = (
        net(to_torch(with_context(obs, c), agent.device, single=True))
        for c in (agent.context(held), np.zeros(2, dtype=np.float32))
    )
    assert not torch.equal(told, untold)
    agent.begin_episode(obs, {**held, "region": "fake_2"}, "fake_2")  # a training episode
    assert agent.learner.buffer.obs[CONTEXT_KEY][0].tolist() == pytest.approx([0.9, 0.0])
    with pytest.raises(DLEError, match="no 'latent'"):
        agent.act(obs, {"region": "held_out", "step": 0}, 0.0, None)


def test_the_env_tells_a_shipped_hidden_regions_declared_probabilities():
    """info["latent"] is the manifest's: pull_out 1 at tjunction_hidden_2, 0 at _1 (no
    cut_in in either); merge_hidden_2 declares a cut_in; tjunction_tailgate_1 a tailgate;
    tjunction_blindside_1 a tailgate and a cut_behind."""
    from dle_sumo.env.dle_env import DLESumoEnv
    from dle_sumo.regions import load_region

    none = {"pull_out": 0.0, "cut_in": 0.0, "tailgate": 0.0, "cut_behind": 0.0}
    assert load_region("tjunction_hidden_1").latent == none
    assert load_region("merge_hidden_2").latent == {**none, "cut_in": 1.0}
    assert load_region("merge_1").latent == none
    assert load_region("tjunction_tailgate_1").latent == {**none, "tailgate": 1.0}
    both = {**none, "tailgate": 1.0, "cut_behind": 1.0}
    assert load_region("tjunction_blindside_1").latent == both
    env = DLESumoEnv("tjunction_hidden_2")
    try:
        _, info = env.reset(seed=0)
        assert info["latent"] == {**none, "pull_out": 1.0}
        *_, info = env.step(1)
        assert info["latent"] == {**none, "pull_out": 1.0}
    finally:
        env.close()


def test_hist_acts_and_learns_on_the_last_k_observations():
    """Acting: the stack at step t holds t-3..t, the first observation repeated after a
    reset. Learning: the buffer gives each slot (s and s') the very stack acting built."""
    agent = make_agent("hist", small(history=4), REGIONS)
    assert isinstance(agent, HistoryAgent)
    rng = np.random.default_rng(1)
    acted = []
    for episode, length in ((0, 6), (1, 3)):
        obs = marked(rng, 100 * episode)
        agent.begin_episode(obs, {"region": "fake_1", "step": 0}, "fake_1")
        for t in range(length):
            stack = agent.stacked(obs, {"step": t})
            acted.append(stack["vehicles"][:, 0, 0].tolist())
            obs = marked(rng, 100 * episode + t + 1)
            agent.store(0, 0.0, False, obs)
    assert acted[:6] == [
        [0, 0, 0, 0],
        [0, 0, 0, 1],
        [0, 0, 1, 2],
        [0, 1, 2, 3],
        [1, 2, 3, 4],
        [2, 3, 4, 5],
    ]
    assert acted[6:] == [[100, 100, 100, 100], [100, 100, 100, 101], [100, 100, 101, 102]]
    buffer = agent.learner.buffer
    slots = np.flatnonzero(buffer.has_step)
    batch = buffer.batch(slots, 1, 0.9, agent.learner.net.input_keys, frames=4)
    assert batch["obs"]["vehicles"][:, :, 0, 0].tolist() == acted
    after = batch["next_obs"]["vehicles"][:, :, 0, 0].tolist()
    assert after[2] == [0, 1, 2, 3] and after[8] == [100, 101, 102, 103]
    assert batch["obs"]["vehicles"].shape[1:3] == (4, buffer.obs["vehicles"].shape[1])
    assert agent.update(rng, 0.0)["td_loss"] >= 0.0  # the wider network learns on it
    with pytest.raises(DLEError, match="no 'step'"):
        agent.act(obs, {}, 0.0, None)


def test_a_history_of_one_is_lm():
    lm = make_agent("lm", small(), REGIONS, seed=5)
    one = make_agent("hist", small(history=1), REGIONS, seed=5)
    assert one.n_params() == lm.n_params()
    pairs = zip(lm.policy.state_dict().values(), one.policy.state_dict().values(), strict=True)
    assert all(torch.equal(a, b) for a, b in pairs)
    obs = random_obs(np.random.default_rng(2), False)
    info = {"region": "fake_1", "step": 0}
    assert one.act(obs, info, 0.0, None) == lm.act(obs, info, 0.0, None)
    with pytest.raises(DLEError, match="history"):
        small(history=17)


def run_config(tmp_path, agent: str, name: str, steps: int) -> TrainConfig:
    return TrainConfig(
        agent=agent,
        regions=tuple(REGIONS),
        steps=steps,
        out=str(tmp_path / name),
        seed=4,
        eval_every=120,
        eval_episodes=1,
        checkpoint_every=60,
        progress=False,
        agent_config=AgentConfig(learning_starts=40, buffer_size=300, batch_size=8),
    )


@pytest.mark.parametrize("agent", ["oracle", "latent_oracle", "hist"])
def test_each_trains_resumes_exactly_and_evaluates(tmp_path, agent):
    """240 steps straight, or cut after a checkpoint (weights_only) and resumed: the same
    weights; the saved model then evaluates, on a held-out region too."""
    full = train(run_config(tmp_path, agent, "full", 240), env=SteppedEnv(REGIONS))
    cut = run_config(tmp_path, agent, "cut", 240)
    train(cut, env=SteppedEnv(REGIONS), stop_after_steps=100)
    state = ckpt.load(tmp_path / "cut" / "checkpoint.pt")
    assert 100 <= state["loop"]["step"] < 240
    train(cut, env=SteppedEnv(REGIONS), resume=True)
    saved = [ckpt.load(d / "model.pt")["policy"] for d in (full, tmp_path / "cut")]
    assert saved[0].keys() == saved[1].keys()
    for a, b in zip(saved[0]["policy"].values(), saved[1]["policy"].values(), strict=True):
        assert torch.equal(a, b)
    regions = [*REGIONS, "fake_3"]
    result = evaluate(full, regions, 1, env=SteppedEnv(regions), write=False)
    assert set(result["regions"]) == set(regions)


@pytest.mark.parametrize("kind", ["oracle", "hist"])
def test_a_checkpoint_round_trip_restores_the_learner(tmp_path, kind):
    rng = np.random.default_rng(3)
    agent = make_agent(kind, small(), REGIONS, seed=1)
    obs = random_obs(rng, False)
    agent.begin_episode(obs, {"region": "fake_2", "step": 0}, "fake_2")
    for t in range(40):
        action = agent.act(obs, {"region": "fake_2", "step": t}, 0.5, rng)
        obs = random_obs(rng, False)
        agent.store(action, float(rng.random()), False, obs)
    agent.update(rng, 0.0)
    ckpt.save_atomic(agent.state_dict(), tmp_path / "state.pt")
    again = make_agent(kind, small(), REGIONS, seed=9)
    ckpt.restore(
        tmp_path / "state.pt", "state", again.load_state_dict, ckpt.load(tmp_path / "state.pt")
    )
    losses = [a.update(np.random.default_rng(7), 0.0) for a in (agent, again)]
    assert losses[0] == losses[1]
    for a, b in zip(
        agent.policy.state_dict().values(), again.policy.state_dict().values(), strict=True
    ):
        assert torch.equal(a, b)


def test_the_hidden_study_holds_seven_policies_and_plans_them(monkeypatch, tmp_path):
    from dle_sumo.experiments.study import plan
    from dle_sumo.experiments.study.policies import GM, HIDDEN, STUDY, colours

    assert list(HIDDEN) == ["LM_1", "LM_2", "LM_12", "LM_oracle", "LM_hist", "GM", "DLE"]
    assert all(HIDDEN[name] is STUDY[name] for name in ("LM_1", "LM_2", "LM_12"))
    assert HIDDEN["GM"] is GM and STUDY["DLE"].variants == ("default", "nolocal")
    assert HIDDEN["DLE"].variants == ("default", "nolocal", "swapped")
    assert all(p.agent in AGENTS for p in HIDDEN.values())
    assert {colours()[n] for n in ("LM_oracle", "LM_hist")} == {"tab:olive", "tab:cyan"}
    monkeypatch.setattr(plan, "STUDY", HIDDEN)
    jobs = plan.jobs_of(plan.StudyConfig(pairs=("merge",), seeds=1, out=str(tmp_path)))
    trained = {j.policy: (j.agent, j.train_regions, j.variants) for j in jobs if j.kind == "train"}
    both = ("merge_1", "merge_2")
    assert trained["LM_oracle"] == ("oracle", both, ("default",))
    assert trained["LM_hist"] == ("hist", both, ("default",))
    assert trained["DLE"] == ("dle", both, ("default", "nolocal", "swapped"))
    assert set(trained) == set(HIDDEN)
