"""Vector scaling for ``hrc-gym perf`` (:mod:`hrc_gym.perf`): Gymnasium's async vector env and
SB3 PPO on ``SubprocVecEnv``, each against one env, with ``info_level="lean"`` where the env
accepts it (the lean-info contract of issue 12; before it exists, ``"full"``, said so in the
result's ``info_level`` and ``note``)."""
from __future__ import annotations

import time

__all__ = ["measure", "lean_kwargs"]


def lean_kwargs(env_id: str, safety_filter: str) -> tuple[dict, str, str]:
    """``(env kwargs, info level, note)``: ``info_level="lean"`` if ``env_id`` accepts it."""
    import gymnasium as gym

    base = {"safety_filter": safety_filter, "action_scale": "normalized"}
    try:
        gym.make(env_id, info_level="lean", **base).close()
    except (TypeError, ValueError, KeyError) as exc:
        return base, "full", f"info_level='lean' not accepted by this env ({type(exc).__name__}): measured with full info"
    return {**base, "info_level": "lean"}, "lean", ""


def _vec_rate(env, steps: int, seed: int) -> float:
    """Env steps/s of a Gymnasium (vector) env under random actions (autoreset on)."""
    env.action_space.seed(seed)
    env.reset(seed=seed)
    n = getattr(env, "num_envs", 1)
    for _ in range(5):  # warm-up: workers started, kernels loaded
        _step(env, n)
    calls = max(1, steps // n)
    t0 = time.perf_counter()
    for _ in range(calls):
        _step(env, n)
    return calls * n / (time.perf_counter() - t0)


def _step(env, n: int) -> None:
    _, _, term, trunc, _ = env.step(env.action_space.sample())
    if n == 1 and (term or trunc):
        env.reset()


def _make(env_id: str, kwargs: dict):
    import gymnasium as gym

    return gym.make("hrc_gym:" + env_id, **kwargs)


def _ppo_rate(venv, steps: int) -> float:
    """Env steps/s of a short PPO ``learn`` (rollouts and updates) on ``venv``."""
    from stable_baselines3 import PPO

    n_steps = max(16, min(512, steps // venv.num_envs))
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=64, n_epochs=4, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=venv.num_envs * n_steps)  # warm-up: one rollout + update
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=True)
    rate = model.num_timesteps / (time.perf_counter() - t0)
    venv.close()
    return rate


def measure(env_id: str, safety_filter: str, *, vec_steps: int, ppo_steps: int, log=print, workers: int = 2) -> dict:
    """``make_vec(workers, "async")`` vs one env and PPO on ``SubprocVecEnv(workers)`` vs one env."""
    import gymnasium as gym

    kwargs, level, note = lean_kwargs(env_id, safety_filter)
    if note:
        log(f"note: {note}")
    one = _make(env_id, kwargs)
    single = _vec_rate(one, vec_steps, 0)
    one.close()
    vec = gym.make_vec("hrc_gym:" + env_id, workers, vectorization_mode="async", **kwargs)
    multi = _vec_rate(vec, vec_steps, 0)
    vec.close()
    out = {"env": env_id, "safety_filter": safety_filter, "info_level": level, "note": note, "workers": workers,
           "make_vec_async": {"one_env_steps_per_s": single, "vec_steps_per_s": multi, "speedup": multi / single}}
    try:
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    except ImportError:
        out["sb3_ppo"] = {"one_env_steps_per_s": None, "vec_steps_per_s": None, "speedup": None,
                          "note": "stable-baselines3 not installed (the [rl] extra)"}
        return out
    fns = [lambda: _make(env_id, kwargs)] * workers
    p1 = _ppo_rate(DummyVecEnv(fns[:1]), ppo_steps)
    pn = _ppo_rate(SubprocVecEnv(fns), ppo_steps)  # SB3 default: forkserver where there is one
    out["sb3_ppo"] = {"one_env_steps_per_s": p1, "vec_steps_per_s": pn, "speedup": pn / p1, "note": ""}
    log(f"make_vec async x{workers}: {multi / single:.2f}x one env; PPO SubprocVecEnv({workers}): {pn / p1:.2f}x")
    return out
