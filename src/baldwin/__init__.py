"""baldwin: evolutionary reinforcement learning in non-stationary robot worlds.

Importing the package registers its Gymnasium environments (`baldwin/ForagingA-v0`, `baldwin/ColorsB-v0`).
"""

__version__ = "0.2.0"

from baldwin.envs import register_envs as _register_envs

_register_envs()
