"""The campaign layer's way to a backend: `baldwin.backends` knows nothing of scenarios or kernels,
so the warm-up that loads the compiled kernels into every Ray worker is handed to it from here."""

from __future__ import annotations

from baldwin.backends import Backend, get_backend


def warm_up_kernels() -> None:
    """One lifetime of each built-in scenario, single-threaded: loads numba's cache (or compiles)."""
    from baldwin.config import load_scenario
    from baldwin.config.genome import LAYOUTS
    from baldwin.simulate import run_population

    for scenario in ("a", "b"):
        run_population(load_scenario(scenario), LAYOUTS[scenario].random(0, 1), 0, parallel=False)


def open_backend(name: str, workers: int | None = None, ray_address: str | None = None) -> Backend:
    """`get_backend` with the kernels' warm-up (the caller closes the backend)."""
    return get_backend(name, workers, ray_address, warm_up=warm_up_kernels)
