"""The evaluated policy as an exponential moving average of the trained weights.

DQN's greedy policy churns: at tjunction_2 the checkpoints of one run collide in 1-19 %
of the same validation episodes (docs/learner.md), so the kept model is a draw from a
policy that has not settled. Averaging the weights over the last ``horizon`` updates
(Polyak averaging of the iterates, as SWA or the target network do) evaluates a
smoothed policy instead. Training never reads the average: acting while training,
the TD targets and the RNG streams are the plain run's, so an averaged run trains to
the same weights and differs only in what is evaluated and saved (model.pt, best.pt).

The average is torch's (``swa_utils.AveragedModel`` with its EMA function) over
``agent.policy``, whatever the agent; it is put into the policy module, in place, for
the evaluations and the saved models, and the trained weights put back after.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator
from contextlib import contextmanager

import torch
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from dle_sumo.agents.base import Agent


class PolicyAverage:
    """An EMA of ``agent.policy``'s weights with decay 1 - 1 / ``horizon`` per update;
    ``horizon`` 0: none (evaluations and saved models use the trained weights)."""

    def __init__(self, agent: Agent, horizon: int):
        self.agent, self.horizon = agent, horizon
        self.average: AveragedModel | None = None
        if horizon > 0:
            decay = 1.0 - 1.0 / horizon
            ema = get_ema_multi_avg_fn(decay)
            self.average = AveragedModel(agent.policy, multi_avg_fn=ema, use_buffers=True)

    def update(self) -> None:
        """After each learner update (its first copies the weights)."""
        if self.average is not None:
            self.average.update_parameters(self.agent.policy)

    @contextmanager
    def in_use(self) -> Iterator[None]:
        """The averaged weights in the policy module while the block runs."""
        if self.average is None:
            yield
            return
        policy = self.agent.policy
        trained = copy.deepcopy(policy.state_dict())
        policy.load_state_dict(self.average.module.state_dict())
        try:
            yield
        finally:
            policy.load_state_dict(trained)

    def state_dict(self) -> dict | None:
        return None if self.average is None else self.average.state_dict()

    def load_state_dict(self, state: dict | None) -> None:
        """Raises ValueError where the checkpoint's average does not match ``horizon``."""
        if (state is None) != (self.average is None):
            held = "no average" if state is None else "an average"
            raise ValueError(f"it holds {held} of the policy, the run's horizon is {self.horizon}")
        if self.average is not None and state is not None:
            self.average.load_state_dict(state)
            count = int(self.average.n_averaged)
            if count < 0:
                raise ValueError(f"its policy average counts {count} updates")

    def weights(self) -> dict[str, torch.Tensor]:
        """The averaged weights (for checks), or the policy's own without an average."""
        module = self.agent.policy if self.average is None else self.average.module
        return module.state_dict()
