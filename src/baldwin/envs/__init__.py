"""Gymnasium environments on the same physics code as the kernels."""


def register_envs() -> None:
    import gymnasium as gym

    if "baldwin/ForagingA-v0" not in gym.registry:
        gym.register(id="baldwin/ForagingA-v0", entry_point="baldwin.envs.foraging_a:ForagingAEnv")
    if "baldwin/ColorsB-v0" not in gym.registry:
        gym.register(id="baldwin/ColorsB-v0", entry_point="baldwin.envs.colors_b:ColorsBEnv")
