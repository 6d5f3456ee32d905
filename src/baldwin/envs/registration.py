"""The Gymnasium ids of baldwin, said once, and their registration.

Gymnasium 1.x registers a package's envs when the package is imported, by its own convention:
`gym.register_envs(baldwin)` (which names the module, so linters keep the import), or an id with
its module, `gym.make("baldwin:baldwin/ForagingA-v0")`, which imports baldwin first. `import baldwin`
calls `install_hook`: it registers at once if Gymnasium is loaded, else right after `gymnasium.envs`
is imported in this interpreter, so that a command that never uses Gymnasium does not pay for
importing it. Gymnasium < 1.0 also reads the `gymnasium.envs` entry-point group of pyproject.toml,
which calls `register`. The registration needs only strings: the env modules load at the first
`gym.make`.

Gymnasium's `make_vec` refuses `vector_kwargs` and `wrappers` for every custom vector env
("vector_entry_point" mode). For baldwin's own ids `register` lets it take them: `make_vec` is
wrapped so that for these ids `vector_kwargs={"autoreset_mode": ...}` reaches the vector env and
`wrappers` are applied in their vector forms (envs.wrappers.vector_wrapped); every other call,
and every other id, goes to Gymnasium's own `make_vec` unchanged.
"""

from __future__ import annotations

import sys

ENVS = {
    "baldwin/ForagingA-v0": {"entry_point": "baldwin.envs.foraging_a:ForagingAEnv",
                             "vector_entry_point": "baldwin.envs.vector:ForagingAVectorEnv"},
    "baldwin/ColorsB-v0": {"entry_point": "baldwin.envs.colors_b:ColorsBEnv",
                           "vector_entry_point": "baldwin.envs.vector:ColorsBVectorEnv"},
}
"""No `max_episode_steps`: a life ends by itself (battery empty, or truncated at `time.lifetime_ticks`),
and a limit on decisions would cut lives at different simulated times (a decision lasts from one tick,
0.5 s, to a CAPTURE's 120-tick timeout, 60 s)."""


def _ours(env_id) -> bool:
    name = getattr(env_id, "id", env_id)
    return isinstance(name, str) and name.split(":")[-1] in ENVS


def _vector_kwargs_too(make_vec):
    """Gymnasium's `make_vec`, taking `vector_kwargs` and `wrappers` for baldwin's ids in the
    vector entry point's mode."""
    import functools

    @functools.wraps(make_vec)
    def make_vec_baldwin(id, num_envs=1, vectorization_mode=None, vector_kwargs=None, wrappers=None, **kwargs):
        mode = getattr(vectorization_mode, "value", vectorization_mode)
        if not (_ours(id) and mode in (None, "vector_entry_point") and (vector_kwargs or wrappers)):
            return make_vec(id, num_envs, vectorization_mode, vector_kwargs, wrappers, **kwargs)
        from baldwin.envs.wrappers import vector_wrapped

        unknown = sorted(set(vector_kwargs or {}) - {"autoreset_mode"})
        if unknown:
            raise ValueError(f"the vector env takes vector_kwargs 'autoreset_mode' only, got {unknown}")
        env = make_vec(id, num_envs, vectorization_mode, None, None, **(vector_kwargs or {}), **kwargs)
        return vector_wrapped(env, wrappers)

    make_vec_baldwin.baldwin_wrapped = make_vec
    return make_vec_baldwin


def _wrap_make_vec() -> None:
    import gymnasium.envs.registration as registration

    if hasattr(registration.make_vec, "baldwin_wrapped"):
        return
    original = registration.make_vec
    registration.make_vec = _vector_kwargs_too(original)
    gymnasium = sys.modules.get("gymnasium")
    if getattr(gymnasium, "make_vec", None) is original:  # else `gymnasium` is still importing it from there
        gymnasium.make_vec = registration.make_vec


def register() -> None:
    """Register the ids that are not registered yet (no re-registration warning on a second call)."""
    import inspect

    # from the submodule: while `gymnasium` itself is still being imported it has no `registry` yet
    from gymnasium.envs.registration import register as gym_register, registry

    vectors = "vector_entry_point" in inspect.signature(gym_register).parameters  # Gymnasium >= 1.0
    for env_id, entry in ENVS.items():
        if env_id not in registry:
            gym_register(id=env_id, entry_point=entry["entry_point"],
                         **({"vector_entry_point": entry["vector_entry_point"]} if vectors else {}))
    if vectors:
        _wrap_make_vec()


class _AfterImport:
    """A meta-path finder that runs `register` once `gymnasium.envs` has been imported."""

    target = "gymnasium.envs"

    def find_spec(self, name, path=None, target=None):
        if name != self.target:
            return None
        import importlib.machinery

        sys.meta_path.remove(self)  # find the real module with the other finders, once
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader
        exec_module = loader.exec_module

        def exec_then_register(module):
            exec_module(module)
            try:
                register()
            except Exception as err:  # a broken registration must not break `import gymnasium`
                print(f"baldwin: could not register its Gymnasium environments: {err}", file=sys.stderr)

        loader.exec_module = exec_then_register
        return spec


def install_hook() -> None:
    """Called by `import baldwin`: register now if Gymnasium is loaded, else once `gymnasium.envs` is."""
    if "gymnasium.envs" in sys.modules:
        register()
    elif not any(isinstance(f, _AfterImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterImport())
