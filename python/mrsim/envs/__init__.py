"""Environments with the APIs learning researchers use (docs/python.md).

- ``RendezvousEnv``: one or more e-pucks in continuous control, the
  Gymnasium ``Env`` API.
- ``EngagementEnv``: the engagement mission of thesis Ch. 5, the five
  behaviours as discrete actions and the Table 5.1 features as observations,
  the PettingZoo ``ParallelEnv`` API.

Where Gymnasium / PettingZoo are installed the classes derive from
``gymnasium.Env`` / ``pettingzoo.ParallelEnv`` and use Gymnasium's spaces;
elsewhere they use ``mrsim.spaces``, which has the same interface.
"""
from .engagement import EngagementEnv
from .rendezvous import RendezvousEnv

__all__ = ["RendezvousEnv", "EngagementEnv"]
