"""Every learner hyperparameter in one typed config; the defaults are the documented ones.

The defaults were chosen for this project's budget (a run of 40 k env steps in a few
minutes on one CPU core), not copied from the paper, which gives none but the discount.
The DQN settings (n-step returns, MSE loss, soft target updates, a buffer that holds the
whole run, a shorter exploration phase) replaced plain one-step DQN with Huber loss and
hard target copies after the learned drivers kept rear-ending their leaders under the
paper's [0, 1] reward; the averaged policy with Adam at 1e-3 replaced the trained
weights at 5e-4 when the drivers stayed slower than the scripted rules: docs/learner.md
has the measurements behind each.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from dle_sumo.errors import Config
from dle_sumo.models.encoders import NetSize

LOSSES = ("mse", "huber")
# gamma below 1 (at 1 nothing bounds the Q-values): 1 / (1 - 0.999) = 1,000 decisions
MAX_GAMMA = 0.999
MAX_N_STEP = 100  # n_step and window: steps each sampled transition walks, per batch
MAX_HISTORY = 16  # history: observations stacked (each one more encoder pass per state)


@dataclass(frozen=True)
class AgentConfig(Config):
    # DQN
    gamma: float = 0.95  # the paper's discount
    # Adam; 1e-3 with the averaged policy below (Polyak-Ruppert: a larger step, its noise
    # averaged out): both together drove better in all four regions (docs/learner.md)
    lr: float = 1e-3
    batch_size: int = 64  # transitions per learner update
    # transitions (~3 KB each); GM splits it over its experts. Large enough to keep the
    # whole run: crash examples must not age out once the policy stops crashing
    buffer_size: int = 60_000
    learning_starts: int = 1_000  # env steps of random-ish play before the first update
    train_every: int = 4  # env steps per learner update (16 samples per env step)
    n_step: int = 3  # n-step returns: a crash reaches the Q-values of the run-up faster
    # "mse" or "huber": under the [0, 1] reward the Q-values grow to ~1 / (1 - gamma) = 20
    # and a crash is an error of that size, which Huber's linear tail would cap at 1
    loss: str = "mse"
    tau: float = 0.005  # soft target updates, target <- tau online + (1 - tau) target ...
    target_every: int = 250  # ... or, with tau = 0, hard copies every this many updates
    max_grad_norm: float = 10.0  # gradients clipped to this norm, per parameter group
    eps_start: float = 1.0  # exploration: epsilon at the start ...
    eps_end: float = 0.05  # ... and after its decay
    eps_fraction: float = 0.25  # share of the run over which epsilon decays linearly
    # prioritized replay (Schaul et al. 2016): transitions drawn with probability
    # ~ (|TD error| + 1e-3)^alpha (Rainbow: 0.6); 0: uniform replay, the default: a full
    # study with 0.6 failed as many safety checks and crashed more (docs/learner.md)
    priority_alpha: float = 0.0
    # its importance-sampling exponent at the start of the run, raised linearly to 1 by
    # the end (full correction of the sampling bias once the values settle)
    priority_beta: float = 0.4
    # the evaluated and saved policy: an exponential moving average of the trained
    # weights over about this many learner updates (agents/averaging.py; 1,000 updates:
    # 4,000 env steps); 0: the trained weights themselves. Training never reads it
    average_horizon: int = 1_000
    # act and bootstrap over info["action_mask"] only (highway-env's available actions):
    # a lane change off the route, faster at the top level, slower at the lowest are
    # never chosen, so no lane change is learned as a way of holding the lane. False:
    # all five always, the paper's
    mask_actions: bool = False
    # DLE
    local_prob: float = 0.5  # share of DLE's episodes that get local data
    alpha: float = 1.0  # weight of I(Y; X_l) against I(S; X_c)
    beta_start: float = 0.1  # weight of L_enb on the encoder; decays linearly ...
    beta_fraction: float = 0.5  # ... to 0 over this share of the run
    window: int = 4  # h: y = [s_{t-h}, a_{t-h}, ..., s_t]
    mine_hidden: int = 64  # width of the MINE statistics networks
    mine_ema: float = 0.01  # MINE's moving average of e^T (its bias correction)
    # LM_hist: the last this many observations stacked, the network's in-episode memory
    history: int = 4
    # network
    size: NetSize = field(default_factory=NetSize)

    RANGES: ClassVar[dict] = {
        "gamma": (0.0, MAX_GAMMA),
        "lr": (0.0, 1.0, True),
        "batch_size": (1, None),
        "buffer_size": (2, None),  # its newest slot waits for its next observation
        "learning_starts": (0, None),
        "train_every": (1, None),
        "n_step": (1, MAX_N_STEP),
        "tau": (0.0, 1.0),
        "target_every": (1, None),
        "max_grad_norm": (0.0, None, True),
        "eps_start": (0.0, 1.0),
        "eps_end": (0.0, 1.0),
        "eps_fraction": (0.0, 1.0),
        "priority_alpha": (0.0, 1.0),
        "priority_beta": (0.0, 1.0),
        "average_horizon": (0, None),
        "local_prob": (0.0, 1.0),
        "alpha": (0.0, None),
        "beta_start": (0.0, None),
        "beta_fraction": (0.0, 1.0),
        "window": (1, MAX_N_STEP),
        "mine_hidden": (1, None),
        "mine_ema": (0.0, 1.0, True),
        "history": (1, MAX_HISTORY),
    }
    CHOICES: ClassVar[dict] = {"loss": LOSSES}
    LIMITS: ClassVar[dict] = {
        ("batch_size",): ("buffer_size", "a batch is drawn from the buffer"),
        ("learning_starts",): ("buffer_size", "the buffer holds the steps before learning"),
    }

    WHERE: ClassVar[str] = "agent config"
    # the fields added after the first saved runs, at the values that replay the code
    # before them: uniform replay (30d2e46); its importance exponent is then unused;
    # history: only LM_hist, which came after it, reads it (the default: no old run differs);
    # average_horizon: the trained weights were the policy before it; mask_actions: all
    # five actions were always open
    OLD_VALUES: ClassVar[dict] = {
        "priority_alpha": 0.0,
        "priority_beta": 0.4,
        "history": 4,
        "average_horizon": 0,
        "mask_actions": False,
    }

    def epsilon(self, step: int, total: int) -> float:
        span = max(1, int(self.eps_fraction * total))
        frac = min(1.0, step / span)
        return self.eps_start + frac * (self.eps_end - self.eps_start)

    def importance_exponent(self, step: int, total: int) -> float:
        """Prioritized replay's beta: priority_beta at the start, 1 at the end."""
        frac = min(1.0, step / max(1, total))
        return self.priority_beta + frac * (1.0 - self.priority_beta)

    def beta(self, step: int, total: int) -> float:
        span = max(1, int(self.beta_fraction * total))
        return self.beta_start * max(0.0, 1.0 - step / span)
