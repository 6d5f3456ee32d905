"""baldwin: evolutionary reinforcement learning in non-stationary robot worlds.

Importing the package registers its Gymnasium environments (`baldwin/ForagingA-v0`, `baldwin/ColorsB-v0`):
at once if Gymnasium is loaded, else as soon as it is (so that a command that never uses Gymnasium
does not pay for importing it).
"""

__version__ = "0.2.0"

from baldwin.envs.registration import install_hook as _install_hook

_install_hook()
