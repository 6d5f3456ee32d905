"""baldwin: evolutionary reinforcement learning in non-stationary robot worlds.

Importing the package registers its Gymnasium environments (`baldwin/ForagingA-v0`, `baldwin/ColorsB-v0`):
at once if Gymnasium is loaded, else as soon as it is (so that a command that never uses Gymnasium
does not pay for importing it). It also points numba's kernel cache at a directory named by a digest
of the kernels' sources (`baldwin.kernel_cache`), so an edited source never runs a stale kernel.
"""

__version__ = "0.2.0"

from baldwin.kernel_cache import use_kernel_cache as _use_kernel_cache

_use_kernel_cache()  # before any kernel is defined: numba's cache keyed by every kernel source (kernel_cache.py)

from baldwin.envs.registration import install_hook as _install_hook  # noqa: E402

_install_hook()
