"""EngagementEnv: the checks of PettingZoo's parallel_api_test written out;
the rule policy written in Python against `mrsim run --policy rule` (same
seed, same decisions, same World state hash); same seed, same episode; bad
input; a closed env, also in the middle of an episode."""
import csv
import json
import warnings
from itertools import chain

import numpy as np
import pytest

import mrsim
from conftest import repo, run_cli
from mrsim.envs import EngagementEnv

WORLD = repo("worlds", "engagement.world")
MISSION_S = 20.0  # a shorter T_m keeps the tests quick; `mrsim run` cannot shorten it, see the CLI test


def rule(features):
    """The rule policy of planners/team/behaviours.h, in Python: under fire
    from a threat it cannot hurt -> Concealment; no task -> Move to the goal;
    the first task within its attack range -> Engagement; else Move to the
    target (actions are option - 1)."""
    if features["threatened_by_unbeatable"]:
        return 1
    if features["first_target_type"] == 0:
        return 3
    if features["first_target_distance_m"] <= features["own_range_m"]:
        return 0
    return 2


def play(env, seed, policy):
    """One episode; returns (decisions, rewards per agent, final hash)."""
    obs, infos = env.reset(seed=seed)
    decisions, total = [], {a: 0.0 for a in env.possible_agents}
    while env.agents:
        actions = {a: policy(infos[a]["features"]) for a in env.agents}
        pending = [a for a in env.agents if infos[a]["decision"]]
        for a in pending:
            decisions.append((round(infos[a]["t_s"], 6), a, actions[a] + 1))
        obs, rewards, terms, truncs, infos = env.step(actions)
        for a, r in rewards.items():
            total[a] += r
    return decisions, total, env.stepper.world().state_hash


def test_parallel_api_test():
    """pettingzoo.test.parallel_api_test, check by check."""
    env = EngagementEnv(mission_time_s=MISSION_S, render_mode="rgb_array")
    # possible_agents, and the space of an agent is one object.
    assert hasattr(env, "possible_agents") and len(env.possible_agents) == 6
    for agent in env.possible_agents:
        assert env.observation_space(agent) is env.observation_space(agent), "observation_space must be cached"
        assert env.action_space(agent) is env.action_space(agent), "action_space must be cached"
    for resets in range(2):
        obs, infos = env.reset(seed=resets)
        assert isinstance(obs, dict) and isinstance(infos, dict)
        assert set(env.agents).issubset(obs.keys()) and set(env.agents).issubset(infos.keys())
        for agent in env.agents:
            assert env.observation_space(agent).contains(obs[agent])
        terminated = {agent: False for agent in env.agents}
        truncated = {agent: False for agent in env.agents}
        live_agents = set(env.agents[:])
        has_finished = set()
        for agent in env.agents:
            env.action_space(agent).seed(resets)
        for _ in range(5000):
            actions = {agent: env.action_space(agent).sample() for agent in env.agents
                       if (agent in terminated and not terminated[agent]) or (agent in truncated and not truncated[agent])}
            obs, rew, terminated, truncated, info = env.step(actions)
            for agent in env.agents:
                assert agent not in has_finished, "agent cannot be revived once dead"
                live_agents.add(agent)
            assert isinstance(obs, dict) and isinstance(rew, dict)
            assert isinstance(terminated, dict) and isinstance(truncated, dict) and isinstance(info, dict)
            for name, value in zip("observation reward terminated truncated info".split(),
                                   [obs, rew, terminated, truncated, info]):
                # parallel_api_test warns here; mrsim's env must not need the warning.
                assert set(value.keys()) == live_agents, f"{name} keys {set(value)} != live agents {live_agents}"
            assert set(env.agents).issubset(set(env.possible_agents))
            for agent in obs:
                assert env.observation_space(agent).contains(obs[agent]), f"observation of {agent} out of its space"
                assert isinstance(rew[agent], float) and np.isfinite(rew[agent])
                assert isinstance(terminated[agent], bool) and isinstance(truncated[agent], bool)
            assert sum(info[a]["decision"] for a in info) <= 1  # one decision answered per step
            for agent, d in chain(terminated.items(), truncated.items()):
                if d:
                    live_agents.discard(agent)
            has_finished |= {agent for agent, d in chain(terminated.items(), truncated.items()) if d}
            if not env.agents:
                assert has_finished == set(env.possible_agents), "not all agents finished, some were skipped over"
                break
        else:
            pytest.fail("the episode did not end in 5000 steps")
        frame = env.render()
        assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    env.close()


def test_rule_policy_in_python_matches_mrsim_run(mrsim_binary, tmp_path):
    out = tmp_path / "run"
    run_cli(mrsim_binary, "run", WORLD, "--seed", "2", "--physics", "kinematic", "--policy", "rule",
            "--out", str(out), "--jobs", "1")
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "options.csv") as f:
        cli = [(round(float(r["t_s"]), 6), r["robot"], r["option"]) for r in csv.DictReader(f)]
    env = EngagementEnv(physics="kinematic")
    decisions, _, final_hash = play(env, 2, rule)
    names = ("engagement", "concealment", "move_to_target", "move_to_goal", "standby")
    assert [(t, a, names[o - 1]) for t, a, o in decisions] == cli
    assert format(final_hash, "016x") == summary["state_hash"]
    r = env.stepper.result()
    assert r["survival_rate"] == summary["survival_rate"] and r["destruction_rate"] == summary["destruction_rate"]
    # The C++ episode with the C++ rule policy: the same hash again.
    cpp = mrsim.run_engagement(env.model, seed=2, physics="kinematic", policy="rule")
    assert format(cpp["state_hash"], "016x") == summary["state_hash"]
    env.close()


def test_same_seed_same_episode_other_seed_other_episode():
    env = EngagementEnv(mission_time_s=MISSION_S)
    rng_policy = lambda seed: (lambda f, g=np.random.Generator(np.random.PCG64(seed)): int(g.integers(5)))
    a = play(env, 4, rng_policy(9))
    b = play(env, 4, rng_policy(9))
    assert a == b
    c = play(env, 5, rng_policy(9))
    assert c[2] != a[2]
    env.close()


def test_rewards_are_the_smdp_rewards():
    """Everyone stands by for T_m = 0.5 s, before the UAVs report a threat: no
    task and no known threat (r1 = r2 = 0), nobody fires or dies (r3 = r4 =
    0), and x_target is the robot's own, unchanged position. The one SMDP
    step, from t = 0 to the final report at the end, pays r5 = -+5
    exp(-d(x_i, x_goal) / diagonal), + once t >= T_m (5.44)."""
    env = EngagementEnv(mission_time_s=0.5)
    obs, infos = env.reset(seed=1)
    for i, agent in enumerate(env.possible_agents):
        assert obs[agent][1] == 0.0  # T
        assert obs[agent][5] == env.model.info["ugvs"][i]["type"]  # k_i
        assert obs[agent][10] == 1.0  # S_i
    total = {a: 0.0 for a in env.possible_agents}
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({a: 4 for a in env.agents})
        for a, r in rewards.items():
            total[a] += r
    assert all(truncs.values()) and not any(terms.values())
    for a in env.possible_agents:
        f = infos[a]["features"]
        assert f["closest_threat_type"] == 0 and f["first_target_type"] == 0  # the premise
    result = env.stepper.result()
    assert result["planning_steps"] == 1
    t_end = env.stepper.t_s
    assert t_end == pytest.approx(0.5)
    info = env.model.info
    goal = np.array(info["mission"]["goal"])
    diagonal = np.hypot(*(np.array(info["arena_max"]) - np.array(info["arena_min"])))
    sign = 1.0 if t_end >= 0.5 else -1.0
    for i, agent in enumerate(env.possible_agents):
        start = np.array(info["ugvs"][i]["pose"][:2])
        assert total[agent] == pytest.approx(sign * 5 * np.exp(-np.hypot(*(start - goal)) / diagonal), rel=1e-9)
    env.close()


def test_bad_input_raises():
    with pytest.raises(mrsim.InputError, match="not an engagement world"):
        EngagementEnv(world=repo("worlds", "rendezvous.world"))
    with pytest.raises(mrsim.InputError, match="physics"):
        EngagementEnv(physics="ode")
    env = EngagementEnv(mission_time_s=MISSION_S)
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    obs, infos = env.reset(seed=1)
    pending = next(a for a in env.agents if infos[a]["decision"])
    with pytest.raises(mrsim.InputError, match="0..4"):
        env.step({a: 7 for a in env.agents})
    with pytest.raises(mrsim.InputError, match="needs an action"):
        env.step({})
    with pytest.raises(mrsim.InputError, match="unknown agent"):
        env.step({"nobody": 0, pending: 0})
    with pytest.raises(mrsim.InputError, match="mission time"):
        EngagementEnv(mission_time_s=-1).reset(seed=1)
    env.close()


def test_closed_env_mid_episode_raises_and_does_not_crash():
    env = EngagementEnv(mission_time_s=MISSION_S, render_mode="rgb_array")
    obs, infos = env.reset(seed=1)
    for _ in range(3):
        env.step({a: 2 for a in env.agents})
    stepper = env.stepper
    world = stepper.world()
    env.close()  # the worker stops in the middle of the episode
    env.close()
    assert stepper.closed
    for call in (lambda: env.step({}), lambda: env.reset(seed=1), env.render, env.state):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    with pytest.raises(mrsim.Error, match="closed"):
        stepper.answer(1)
    with pytest.raises(mrsim.Error, match="no result"):
        stepper.result()
    # The episode's World can still be read, not changed.
    assert world.ugv_states().shape == (6, 6)
    with pytest.raises(mrsim.Error, match="read-only"):
        world.step()
    # Dropping an env that was never closed, in the middle of an episode.
    env2 = EngagementEnv(mission_time_s=MISSION_S)
    env2.reset(seed=1)
    del env2
