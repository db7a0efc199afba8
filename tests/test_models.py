"""Encoder, Q-network, parameter counts, the replay ring and its trajectory windows."""

from dataclasses import replace

import numpy as np
import pytest
import torch
from fakes import random_obs

from dle_sumo import spec
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.agents.obs import to_torch
from dle_sumo.agents.replay import ReplayBuffer, y_dim
from dle_sumo.errors import DLEError
from dle_sumo.models.encoders import DecisionEncoder, NetSize, with_road_inputs
from dle_sumo.models.qnet import QNetwork, count_parameters

torch.set_num_threads(1)


def batch(n, local, seed=0):
    rng = np.random.default_rng(seed)
    obs = [random_obs(rng, bool(lo)) for lo in np.broadcast_to(local, (n,))]
    return to_torch({k: np.stack([o[k] for o in obs]) for k in obs[0]}, "cpu")


def test_parameter_counts_dle_equals_lm_gm_is_n_times():
    cfg = AgentConfig()
    lm = make_agent("lm", cfg, ["a"])
    dle = make_agent("dle", cfg, ["a", "b"])
    for n in (2, 3):
        gm = make_agent("gm", cfg, [f"r{i}" for i in range(n)])
        assert gm.n_params() == n * lm.n_params()
    assert dle.n_params() == lm.n_params()
    assert lm.n_params() == count_parameters(QNetwork(cfg.size, use_local=False))


def test_x_l_differs_from_x_c_only_with_local_data():
    torch.manual_seed(0)
    enc = DecisionEncoder(NetSize())
    obs = batch(6, [1, 0, 1, 0, 1, 1])
    local = obs["local_mask"][:, 0]
    x_c, x_l = enc(obs, local)
    off = local == 0
    assert torch.equal(x_c[off], x_l[off])
    assert not torch.allclose(x_c[~off], x_l[~off])
    # the branch on a subset of rows equals running it on the whole batch
    _, full = enc(obs, torch.ones(6))
    assert torch.allclose(x_l[~off], full[~off], atol=1e-6)


def test_absent_vehicles_have_no_effect():
    torch.manual_seed(0)
    net = QNetwork(NetSize(), use_local=True)
    obs = batch(3, 1)
    obs["vehicle_mask"][:, 4:] = 0.0
    q = net(obs)
    obs["vehicles"][:, 4:] = 3.0
    assert torch.allclose(q, net(obs))


def test_dueling_head_splits_value_and_advantage():
    """Q's mean over actions is the value stream; Q minus that mean is the advantage
    stream minus its own mean; the plain head (dueling off) has no such streams."""
    torch.manual_seed(0)
    net = QNetwork(NetSize(dueling=True), use_local=False)
    x = net.encode(batch(5, 0))[0]
    q = net.head(x)
    h = net.head.body(x)
    value, advantage = net.head.value(h), net.head.advantage(h)
    assert torch.allclose(q.mean(dim=1, keepdim=True), value, atol=1e-5)
    assert torch.allclose(q - value, advantage - advantage.mean(dim=1, keepdim=True), atol=1e-5)
    plain = QNetwork(NetSize(), use_local=False)
    assert not hasattr(plain.head, "value")
    assert count_parameters(net) == count_parameters(plain) + NetSize().head + 1


def test_lm_ignores_local_data():
    torch.manual_seed(0)
    net = QNetwork(NetSize(), use_local=False)
    obs = batch(4, 1)
    q = net(obs)
    obs["nodes"] = torch.randn_like(obs["nodes"])
    assert torch.equal(q, net(obs))


def test_networks_read_only_their_input_keys():
    """LM and GM act and learn on the vehicle keys alone; DLE gets every key."""
    rng = np.random.default_rng(0)
    lm = make_agent("lm", AgentConfig(batch_size=4, learning_starts=0), ["a"])
    dle = make_agent("dle", AgentConfig(batch_size=4, learning_starts=0), ["a"])
    assert set(lm.policy.input_keys) == {"vehicles", "vehicle_mask", "local_mask"}
    assert set(dle.policy.input_keys) == set(spec.observation_space().spaces)
    obs = random_obs(rng, False)
    vehicles_only = {k: obs[k] for k in lm.policy.input_keys}
    q = lm.policy(to_torch(obs, "cpu", single=True))
    assert torch.equal(q, lm.policy(to_torch(vehicles_only, "cpu", single=True)))
    for agent in (lm, dle):
        agent.begin_episode(random_obs(rng, True), {}, "a")
        for t in range(8):
            agent.store(t % 5, 0.5, False, random_obs(rng, True))
        _, b = agent.learner.sample(rng)
        assert set(b["obs"]) - {"road"} == set(agent.policy.input_keys)
        assert np.isfinite(agent.update(rng, 0.1)["td_loss"])


def test_to_torch_shares_arrays_of_its_dtype_and_copies_the_others():
    obs = random_obs(np.random.default_rng(0), True)
    out = to_torch(obs, "cpu")
    assert np.shares_memory(out["nodes"].numpy(), obs["nodes"])  # float32 as stored
    frozen = obs["vehicles"].copy()
    frozen.flags.writeable = False  # torch must not share a read-only array
    odd = {"vehicles": frozen, "edges": obs["edges"].astype(np.int32)}
    t = to_torch(odd, "cpu", single=True)
    assert t["vehicles"].shape == (1, *frozen.shape) and t["edges"].dtype == torch.int64
    assert not np.shares_memory(t["vehicles"].numpy(), frozen)
    assert torch.equal(t["vehicles"][0], torch.as_tensor(frozen.copy()))
    assert torch.equal(t["edges"][0], torch.as_tensor(obs["edges"]))


def test_replay_ring_wraps_and_keeps_next_obs():
    rng = np.random.default_rng(0)
    buf = ReplayBuffer(capacity=7, space=spec.observation_space())
    step = 0

    def obs_of(k):
        o = random_obs(rng, False)
        o["vehicles"][0, 0] = k / 100  # tag the observation with its global step
        return o

    for _ in range(5):
        buf.start_episode(obs_of(step))
        for t in range(3):
            step += 1
            buf.add(t, float(step), t == 2, obs_of(step))
        step += 1  # the next episode's first obs gets a fresh tag
    idx = buf.sample_indices(50, rng)
    b = buf.batch(idx)
    tag = np.round(b["obs"]["vehicles"][:, 0, 0] * 100)
    nxt = np.round(b["next_obs"]["vehicles"][:, 0, 0] * 100)
    assert np.all(nxt == tag + 1)
    assert np.all(b["reward"] == nxt)
    assert len(buf) <= 7


@pytest.mark.parametrize("episodes", [1, 5])  # 5 episodes of 4 slots wrap the ring of 7
def test_replay_state_holds_the_filled_slots_and_restores_the_ring(episodes):
    rng = np.random.default_rng(0)
    buf = ReplayBuffer(capacity=7, space=spec.observation_space())
    for _ in range(episodes):
        buf.start_episode(random_obs(rng, True))
        for t in range(3):
            buf.add(t, float(t), t == 2, random_obs(rng, True))
    state = buf.state_dict()
    assert len(state["action"]) == min(4 * episodes, 7)  # not the whole preallocated ring
    again = ReplayBuffer(capacity=7, space=spec.observation_space())
    again.start_episode(random_obs(rng, False))  # leftovers of its own are cleared
    again.add(1, 9.0, False, random_obs(rng, False))
    again.load_state_dict(state)
    for key, array in buf.obs.items():
        assert np.array_equal(array, again.obs[key]), key
    buf.update_priorities(np.array([0, 2]), np.array([3.0, -0.5]))
    state = buf.state_dict()
    again.load_state_dict(state)
    fields = ("action", "reward", "terminated", "has_step", "ep_step", "priority", "head")
    for key in (*fields, "written", "max_priority"):
        assert np.array_equal(getattr(buf, key), getattr(again, key)), key
    idx = buf.sample_indices(20, np.random.default_rng(1), window=2)
    assert np.array_equal(idx, again.sample_indices(20, np.random.default_rng(1), window=2))
    drawn = [b.sample_prioritized(20, np.random.default_rng(1), 0.4, 2) for b in (buf, again)]
    assert all(np.array_equal(a, b) for a, b in zip(*drawn, strict=True))
    small = ReplayBuffer(capacity=3, space=spec.observation_space())
    with pytest.raises(DLEError, match="holds .* slots, more than this buffer's 3"):
        small.load_state_dict(state)


def test_prioritized_sampling_follows_the_priorities():
    """P(i) ~ priority^alpha over the stored transitions, the weights (N P(i))^-beta over
    their largest; a new transition gets the largest priority seen; the pending slot and,
    with a window, slots without an intact window are never drawn."""
    rng = np.random.default_rng(0)
    alpha, beta = 0.5, 0.4
    buf = ReplayBuffer(capacity=12, space=spec.observation_space(), alpha=alpha)
    buf.start_episode(random_obs(rng, False))
    for t in range(4):
        buf.add(t, 0.0, False, random_obs(rng, False))
    buf.update_priorities(np.arange(4), np.array([1.0, 3.0, 0.0, -7.0]))
    assert buf.max_priority == pytest.approx(7.001**alpha)
    buf.add(4, 0.0, True, random_obs(rng, False))
    assert buf.priority[4] == pytest.approx(7.001**alpha)  # a new one: the largest seen
    expected = (np.abs([1.0, 3.0, 0.0, 7.0, 7.0]) + 1e-3) ** alpha
    expected /= expected.sum()
    idx, weights = buf.sample_prioritized(40_000, np.random.default_rng(1), beta)
    assert set(idx) <= set(range(5))  # never the pending slot 5
    share = np.bincount(idx, minlength=5) / idx.size
    assert np.allclose(share, expected, atol=0.01), share
    w = (5 * expected[idx]) ** -beta
    assert np.allclose(weights, w / w.max(), rtol=1e-5)
    ring = ReplayBuffer(capacity=6, space=spec.observation_space(), alpha=alpha)
    ring.start_episode(random_obs(rng, False))
    for t in range(9):  # one long episode wraps the ring: the oldest windows are cut
        ring.add(t % 5, 0.0, False, random_obs(rng, False))
    cut = ~ring.valid(np.arange(6), window=3) & ring.has_step
    assert cut.any()
    windowed, _ = ring.sample_prioritized(2_000, np.random.default_rng(2), beta, window=3)
    assert ring.valid(windowed, window=3).all()


def test_uniform_replay_is_the_default_off_switch():
    """priority_alpha = 0 samples as before prioritized replay existed: the same indices
    as ``sample_indices`` from the same generator, and no weights."""
    cfg = AgentConfig(batch_size=8, learning_starts=0, priority_alpha=0.0)
    agent = make_agent("lm", cfg, ["a"])
    rng = np.random.default_rng(0)
    agent.learner.buffer.start_episode(random_obs(rng, False))
    for t in range(30):
        agent.learner.buffer.add(t % 5, 1.0, False, random_obs(rng, False))
    idx, batch = agent.learner.sample(np.random.default_rng(3))
    assert "weight" not in batch
    assert np.array_equal(idx, agent.learner.buffer.sample_indices(8, np.random.default_rng(3)))
    prioritized = make_agent("lm", replace(cfg, priority_alpha=0.6), ["a"])
    prioritized.learner.buffer.load_state_dict(agent.learner.buffer.state_dict())
    _, batch = prioritized.learner.sample(np.random.default_rng(3), importance=0.4)
    assert batch["weight"].shape == (8,) and float(batch["weight"].max()) == 1.0


def test_n_step_returns_stop_at_the_episode_end():
    rng = np.random.default_rng(0)
    buf = ReplayBuffer(capacity=20, space=spec.observation_space())
    gamma = 0.5
    # episode 1: 3 steps ending in a termination; episode 2: 2 steps, then truncated
    for rewards, last_terminates in (([1.0, 2.0, 4.0], True), ([8.0, 16.0], False)):
        buf.start_episode(random_obs(rng, False))
        for t, r in enumerate(rewards):
            buf.add(0, r, last_terminates and t == len(rewards) - 1, random_obs(rng, False))
    b = buf.batch(np.array([0, 1, 2, 4, 5]), n_step=3, gamma=gamma)
    assert b["reward"].tolist() == [1 + 0.5 * 2 + 0.25 * 4, 2 + 0.5 * 4, 4, 8 + 0.5 * 16, 16]
    assert b["discount"].tolist() == [0.0, 0.0, 0.0, 0.25, 0.5]  # terminal: no bootstrap
    # the truncated episode bootstraps from its final observation (slot 6)
    assert np.array_equal(
        b["next_obs"]["vehicles"][3], buf.observations(np.array([6]))["vehicles"][0]
    )
    one = buf.batch(np.array([0, 4]), n_step=1, gamma=gamma)
    assert one["reward"].tolist() == [1.0, 8.0] and one["discount"].tolist() == [0.5, 0.5]


def test_n_step_returns_across_the_ring_end():
    rng = np.random.default_rng(1)
    buf = ReplayBuffer(capacity=5, space=spec.observation_space())
    buf.start_episode(random_obs(rng, False))
    for t in range(7):  # 8 observations into 5 slots: the episode wraps around the ring
        buf.add(0, float(t + 1), False, random_obs(rng, False))
    # slots now hold steps 3..6 (rewards 4, 5, 6, 7) and the pending obs at slot 2
    assert buf.head == 2 and buf.reward[3] == 4.0 and buf.reward[1] == 7.0
    b = buf.batch(np.array([3, 4, 0, 1]), n_step=3, gamma=0.5)
    assert b["reward"].tolist() == [4 + 2.5 + 1.5, 5 + 3 + 1.75, 6 + 3.5, 7.0]
    assert b["discount"].tolist() == [0.125, 0.125, 0.25, 0.5]  # cut at the pending slot
    expected_boot = buf.observations(np.array([1, 2, 2, 2]))["vehicles"]
    assert np.array_equal(b["next_obs"]["vehicles"], expected_boot)


def test_windows_pad_at_episode_start():
    rng = np.random.default_rng(0)
    buf = ReplayBuffer(capacity=50, space=spec.observation_space())
    buf.start_episode(random_obs(rng, False))
    for t in range(5):
        buf.add(t % 5, 0.0, False, random_obs(rng, False))
    h = 3
    y = buf.windows(np.array([0, 4]), h)
    assert y.shape == (2, y_dim(h))
    s_dim = spec.N_VEHICLES * spec.VEHICLE_FEATURES
    block = s_dim + len(spec.ACTIONS)
    # slot 0: all earlier states are s_0, actions zero
    first = y[0]
    for j in range(h):
        assert np.allclose(first[j * block : j * block + s_dim], first[h * block :])
        assert not first[j * block + s_dim : (j + 1) * block].any()
    # slot 4: actions 1, 2, 3 taken from slots 1, 2, 3
    acts = [np.argmax(y[1][j * block + s_dim : (j + 1) * block]) for j in range(h)]
    assert acts == [1, 2, 3]
    assert buf.valid(np.array([0, 4]), h).all()


def test_window_sampling_skips_overwritten_history():
    rng = np.random.default_rng(0)
    buf = ReplayBuffer(capacity=10, space=spec.observation_space())
    buf.start_episode(random_obs(rng, False))
    for t in range(25):  # one long episode: the ring holds only its last 10 states
        buf.add(t % 5, 0.0, False, random_obs(rng, False))
    idx = buf.sample_indices(200, rng, window=4)
    age = (buf.head - idx) % buf.capacity
    assert np.all(age <= buf.capacity - 1 - 4) and np.all(age >= 1)  # history kept, not pending
    assert not buf.valid(np.array([(buf.head + 1) % 10]), 4).any()  # the oldest slot


def test_prepared_road_inputs_give_the_same_encoding_on_mixed_batches():
    # with_road_inputs selects the rows with local data and builds their adjacency once;
    # the encoding must be the same, to the bit, as building them in the pass
    torch.manual_seed(0)
    enc = DecisionEncoder(NetSize())
    obs = batch(7, [1, 0, 0, 1, 0, 1, 1], seed=3)
    local = obs["local_mask"][:, 0]
    plain = enc(obs, local)
    (pre,) = with_road_inputs(obs)
    assert pre["road"]["rows"].tolist() == [0, 3, 5, 6]
    assert pre["road"]["adjacency"].shape[0] == 4
    for a, b in zip(plain, enc(pre, local), strict=True):
        assert torch.equal(a, b)
    # two batches prepared together (obs and next_obs: one adjacency scatter) too
    other = batch(5, [0, 1, 1, 0, 1], seed=4)
    pre, pre_other = with_road_inputs(obs, other)
    for plain_b, b, flags in ((obs, pre, local), (other, pre_other, other["local_mask"][:, 0])):
        for a, c in zip(enc(plain_b, flags), enc(b, flags), strict=True):
            assert torch.equal(a, c)
    # other flags than the batch's own do not reuse the prepared rows
    for a, b in zip(enc(obs, torch.ones(7)), enc(pre, torch.ones(7)), strict=True):
        assert torch.equal(a, b)


def _dle_with_batches(beta_start):
    agent = make_agent("dle", AgentConfig(batch_size=16, beta_start=beta_start), ["a"])
    rng = np.random.default_rng(0)
    for episode in range(3):
        agent.begin_episode(random_obs(rng, episode % 2 == 0), {}, "a")
        for _ in range(20):
            agent.store(int(rng.integers(5)), 0.1, False, random_obs(rng, episode % 2 == 0))
    return agent, rng


def test_dle_skips_mine_once_beta_is_zero():
    agent, rng = _dle_with_batches(0.1)
    learner = agent.learner
    assert "mi_c" in agent.update(rng, beta=0.1)  # MINE trained once: Adam has momentum

    def snapshot(*modules):
        return [p.detach().clone() for m in modules for p in m.parameters()]

    def same(a, b):
        return all(torch.equal(x, y) for x, y in zip(a, b, strict=True))

    mine, net = snapshot(learner.mine_c, learner.mine_l), snapshot(learner.net)
    assert "mi_c" not in agent.update(rng, beta=0.0)
    assert same(mine, snapshot(learner.mine_c, learner.mine_l))  # no step, not even momentum
    assert not same(net, snapshot(learner.net))


def test_dle_clips_q_network_and_mine_gradients_separately(monkeypatch):
    # a tiny max norm: each group must be clipped to it on its own, so the Q-network's
    # gradient direction is the one it would have without the MINE networks beside it
    agent, rng = _dle_with_batches(0.1)
    learner = agent.learner
    learner.cfg = replace(learner.cfg, max_grad_norm=1e-3)
    seen = {}

    def capture(*args, **kwargs):
        for name, group in (("net", learner.net), ("mine", learner.mine_c)):
            grads = [p.grad for p in group.parameters() if p.grad is not None]
            seen[name] = float(torch.linalg.vector_norm(torch.stack([g.norm() for g in grads])))

    monkeypatch.setattr(learner.optimizer, "step", capture)
    learner.update(rng, beta=0.1)
    assert seen["net"] == pytest.approx(1e-3, rel=1e-3)
    # MINE's group holds mine_c and mine_l, so mine_c alone is at most the max norm
    assert 0 < seen["mine"] <= 1e-3 * (1 + 1e-3)
    assert len(learner.clip_groups()) == 2


def test_replay_storage_follows_the_observation_space():
    """A key added to the space is stored compactly and sampled back in its own dtype."""
    from gymnasium import spaces

    space = spec.observation_space()
    space = spaces.Dict({**space.spaces, "signal": spaces.Box(0, 1000, shape=(3,), dtype=np.int64)})
    buf = ReplayBuffer(capacity=4, space=space)
    assert buf.obs["signal"].dtype == np.uint16 and buf.obs["node_mask"].dtype == np.uint8
    rng = np.random.default_rng(0)
    first, second = (
        {**random_obs(rng, local=True), "signal": np.array([0, 999, 1000])} for _ in range(2)
    )
    buf.start_episode(first)
    buf.add(1, 0.5, False, second)
    out = buf.observations(np.array([0]))
    for key, box in space.spaces.items():
        assert out[key].dtype == box.dtype, key
    assert out["signal"][0].tolist() == [0, 999, 1000]
    assert np.array_equal(out["vehicles"][0], first["vehicles"])  # float32 kept exactly


def test_gm_refuses_two_regions_at_one_global_position():
    from dle_sumo.models.moe import MixtureOfExperts

    moe = MixtureOfExperts(NetSize(), ["a", "b"])
    moe.set_position("a", (0.0, 0.0))
    moe.set_position("a", (5.0, 5.0))  # a region keeps its first anchor
    with pytest.raises(DLEError, match=r"'a' and 'b' share global_position \[0.0, 0.0\]"):
        moe.set_position("b", (0.0, 0.0))
    moe.set_position("b", (1000.0, 0.0))
    assert moe.route((900.0, 0.0)) == 1 and moe.route((5.0, 5.0)) == 0
