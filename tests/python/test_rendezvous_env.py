"""RendezvousEnv: the checks of Gymnasium's env checker
(gymnasium.utils.env_checker.check_env and its passive checker), written
out; same seed, same episode; the Python loop against the same loop in C++;
bad input; a closed env."""
import inspect

import numpy as np
import pytest

import mrsim
from mrsim import spaces
from mrsim.envs import RendezvousEnv


def data_equivalence(a, b):
    """Gymnasium's data_equivalence: same types, same keys, same values."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(data_equivalence(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(data_equivalence(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    return a == b


def is_space(s):
    return all(hasattr(s, k) for k in ("shape", "dtype", "sample", "contains", "seed", "np_random"))


def check_obs(obs, space, method):
    """The passive checker's check_obs."""
    assert isinstance(obs, np.ndarray), f"{method}: the observation must be a numpy array"
    assert obs.shape == space.shape, f"{method}: observation shape {obs.shape} != {space.shape}"
    assert obs.dtype == space.dtype, f"{method}: observation dtype {obs.dtype} != {space.dtype}"
    assert np.all(np.isfinite(obs)), f"{method}: the observation has NaN or infinity"
    assert space.contains(obs), f"{method}: the observation is not in the observation space"


@pytest.fixture(params=[None, 1], ids=["three-robots", "one-robot"])
def env(request):
    e = RendezvousEnv(robots=request.param, physics="kinematic", render_mode="rgb_array", time_limit_s=2.0)
    yield e
    e.close()


def test_env_checker(env):
    # The spaces (check_env: "observation_space" / "action_space" attributes are Spaces).
    assert is_space(env.observation_space) and is_space(env.action_space)
    assert isinstance(env.action_space, spaces.Box)
    assert np.all(env.action_space.low < env.action_space.high)
    assert np.all(np.isfinite(env.action_space.low)) and np.all(np.isfinite(env.action_space.high))
    # The metadata and render mode (check_env's render check).
    assert env.render_mode in env.metadata["render_modes"]
    assert isinstance(env.metadata["render_fps"], int)
    # reset's signature: keyword seed and options (check_reset_seed, check_reset_options).
    params = inspect.signature(env.reset).parameters
    assert "seed" in params and params["seed"].default is None
    assert "options" in params and params["options"].default is None
    # check_reset_return_type and the passive reset checker.
    result = env.reset(seed=123)
    assert isinstance(result, tuple) and len(result) == 2
    obs1, info = result
    check_obs(obs1, env.observation_space, "reset")
    assert isinstance(info, dict)
    # check_reset_seed: the same seed, the same observation; np_random is a seeded Generator.
    assert isinstance(env.np_random, np.random.Generator)
    seed_123_rng = env.np_random.bit_generator.state
    obs2, _ = env.reset(seed=123)
    assert data_equivalence(obs1, obs2)
    assert env.np_random.bit_generator.state == seed_123_rng
    obs3, _ = env.reset()  # without a seed: the generator goes on
    check_obs(obs3, env.observation_space, "reset")
    env.reset(seed=456)
    assert env.np_random.bit_generator.state != seed_123_rng
    # check_reset_options.
    env.reset(options={})
    # The passive step checker: the 5-tuple's types.
    env.reset(seed=123)
    env.action_space.seed(123)
    for _ in range(5):
        result = env.step(env.action_space.sample())
        assert isinstance(result, tuple) and len(result) == 5
        obs, reward, terminated, truncated, info = result
        check_obs(obs, env.observation_space, "step")
        assert isinstance(reward, (float, int, np.floating, np.integer)) and np.isfinite(reward)
        assert isinstance(terminated, (bool, np.bool_)) and isinstance(truncated, (bool, np.bool_))
        assert isinstance(info, dict)
    # check_step_determinism: two resets with one seed and one action, equal results.
    outs = []
    for _ in range(2):
        env.reset(seed=123)
        env.action_space.seed(123)
        outs.append(env.step(env.action_space.sample()))
    assert all(data_equivalence(a, b) for a, b in zip(*outs))
    # The render check: rgb_array frames (H, W, 3) uint8.
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.shape == (240, 320, 3)
    # A whole episode ends by truncation at the time limit (2 s = 40 steps).
    env.reset(seed=1)
    steps = 0
    while True:
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == 40


def test_same_seed_same_episode_and_the_cpp_loop_agrees():
    env = RendezvousEnv(physics="bullet")
    rng = np.random.Generator(np.random.PCG64(7))
    actions = rng.uniform(env.action_space.low, env.action_space.high, size=(60,) + env.action_space.shape)

    def episode(seed):
        env.reset(seed=seed)
        hashes = []
        for a in actions:
            env.step(a)
            hashes.append(env.state_hash)
        return hashes

    first, second = episode(5), episode(5)
    assert first == second
    assert len(set(first)) == len(first)  # the hash sees every step
    # The same commands in the C++ loop of World.run_commands: the same state hash.
    world = mrsim.World(env.model, seed=5, physics="bullet", uavs=False, c2=False)
    assert world.run_commands(np.clip(actions, env.action_space.low, env.action_space.high), env.substeps) == first[-1]
    env.close()


def test_reward_is_the_progress_towards_the_standoff_points():
    env = RendezvousEnv(physics="kinematic")
    obs, info = env.reset(seed=1)
    d0 = np.hypot(obs[:, 6], obs[:, 7])
    # Turn each robot towards its stand-off point and drive: the reward is
    # the decrease of the summed distance.
    heading = np.arctan2(obs[:, 3], obs[:, 2])
    bearing = np.arctan2(obs[:, 7], obs[:, 6])
    turn = np.clip(np.angle(np.exp(1j * (bearing - heading))) / 0.05, -2.0, 2.0)
    obs, reward, *_ = env.step(np.stack([np.full(3, 0.1), turn], axis=1))
    d1 = np.hypot(obs[:, 6], obs[:, 7])
    assert reward == pytest.approx(float(np.sum(d0 - d1)), abs=1e-12)
    assert 0 < reward < 3 * 0.1 * 0.05 + 1e-9
    env.close()


def test_bad_input_raises():
    with pytest.raises(mrsim.InputError, match="robots"):
        RendezvousEnv(robots=["ugv9"])
    with pytest.raises(mrsim.InputError, match="render_mode"):
        RendezvousEnv(render_mode="human")
    with pytest.raises(mrsim.InputError, match="no rendezvous target"):
        RendezvousEnv(world=mrsim.load_world(__import__("conftest").repo("worlds", "engagement.world")))
    env = RendezvousEnv(physics="kinematic")
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((3, 2)))
    env.reset(seed=1)
    with pytest.raises(mrsim.InputError, match="shape"):
        env.step(np.zeros(2))
    with pytest.raises(mrsim.InputError, match="finite"):
        env.step(np.full((3, 2), np.inf))
    with pytest.raises(mrsim.InputError, match="seed"):
        env.reset(seed=-1)
    env.close()


def test_closed_env_raises_and_does_not_crash():
    env = RendezvousEnv(physics="kinematic", render_mode="rgb_array")
    env.reset(seed=1)
    env.close()
    env.close()  # twice is fine
    for call in (lambda: env.step(np.zeros((3, 2))), lambda: env.reset(seed=1), env.render):
        with pytest.raises(RuntimeError, match="closed"):
            call()
