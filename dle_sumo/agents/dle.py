"""DLE: DQN on one network that learns the basic (x_c) and enhanced (x_l) policies, plus
the MINE objective L_enb = -beta (I(S; X_c) + alpha I(Y; X_l)) on the encoder.

Algorithm 1's second buffer D~ of (y, x_l, x_c, s) is realised over the replay ring: s and
the window y are read from the stored states, and x_c, x_l are re-encoded with the
current encoder when sampled. Stored encodings would be stale and, detached, could not
carry L_enb's gradient into the encoder, which is the point of the loss.

The statistics networks get the full MINE gradient while beta > 0 (their estimates
stay meaningful while beta decays); the encoder gets it scaled by beta through
``scale_grad``, so one backward pass serves both and the TD loss. Once beta reaches 0
MINE is skipped. Gradient norms are clipped per group (Q-network, statistics networks),
so the statistics networks' gradients never shrink the TD step (the encoder's share of
L_enb, scaled by beta, is clipped with the Q-network it belongs to).
"""

from __future__ import annotations

import torch

from dle_sumo import spec
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.dqn import DQNAgent, DQNLearner
from dle_sumo.agents.replay import y_dim
from dle_sumo.models.mine import MINE
from dle_sumo.models.qnet import QNetwork


def scale_grad(x: torch.Tensor, scale: float) -> torch.Tensor:
    """Same value as x; the gradient flowing back through it is multiplied by ``scale``."""
    return scale * x + (1.0 - scale) * x.detach()


class DLELearner(DQNLearner):
    def __init__(self, net: QNetwork, cfg: AgentConfig, capacity: int, device: torch.device):
        state_dim = net.encoder.state_dim
        s_dim = spec.N_VEHICLES * spec.VEHICLE_FEATURES
        self.mine_c = MINE(s_dim, state_dim, cfg.mine_hidden, cfg.mine_ema).to(device)
        self.mine_l = MINE(y_dim(cfg.window), state_dim, cfg.mine_hidden, cfg.mine_ema).to(device)
        self.shuffle = torch.Generator().manual_seed(0)  # reseeded by the agent
        self.window = cfg.window  # batches need intact windows y
        super().__init__(net, cfg, capacity, device)

    def clip_groups(self):
        return [list(self.net.parameters()), [*self.mine_c.parameters(), *self.mine_l.parameters()]]

    def extra_loss(self, idx, batch, encoded, beta: float):
        if beta <= 0.0:
            # L_enb no longer reaches the encoder: the statistics networks would train
            # for nothing (and their estimates are not reported past this point)
            return None, {}
        obs = batch["obs"]
        _, x_c, x_l = encoded
        s = (obs["vehicles"] * obs["vehicle_mask"].unsqueeze(-1)).flatten(1)
        loss_c, mi_c = self.mine_c(s, scale_grad(x_c, beta), self.shuffle)
        loss = loss_c
        logs = {"mi_c": float(mi_c)}
        local = obs["local_mask"][:, 0] > 0.5
        if int(local.sum()) >= 2:
            # I(Y; X_l) only where the state carries local data
            y_np = self.buffer.windows(idx[local.cpu().numpy()], self.cfg.window)
            y = torch.as_tensor(y_np, device=self.device)
            loss_l, mi_l = self.mine_l(y, scale_grad(x_l[local], beta), self.shuffle)
            loss = loss + self.cfg.alpha * loss_l
            logs["mi_l"] = float(mi_l)
        return loss, logs

    def state_dict(self) -> dict:
        state = super().state_dict()
        state["mine_c"] = self.mine_c.state_dict()
        state["mine_l"] = self.mine_l.state_dict()
        state["shuffle"] = self.shuffle.get_state()
        return state

    def load_state_dict(self, state: dict) -> None:
        self.mine_c.load_state_dict(state["mine_c"])
        self.mine_l.load_state_dict(state["mine_l"])
        self.shuffle.set_state(state["shuffle"].cpu())  # CPU bytes, wherever the load mapped them
        super().load_state_dict(state)


class DLEAgent(DQNAgent):
    """One network, local data in a share ``local_prob`` of the episodes, MINE on top."""

    kind = "dle"
    use_local = True

    def make_learner(self, net: QNetwork) -> DQNLearner:
        return DLELearner(net, self.cfg, self.cfg.buffer_size, self.device)

    def seed(self, seed: int) -> None:
        assert isinstance(self.learner, DLELearner)
        self.learner.shuffle.manual_seed(seed)
