"""Lifetimes: populations run through the compiled kernels (`lifetimes.py`), single lifetimes traced
tick by tick through the reference (`trace.py`). `baldwin.simulate` re-exports the population API, so
`from baldwin.simulate import run_population` reads as before.
"""

from baldwin.simulate.lifetimes import *  # noqa: F401,F403
