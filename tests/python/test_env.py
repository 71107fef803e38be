"""TrackingEnv against the points of Gymnasium's check_env (Gymnasium is not installed here):
reset/step signatures and types, space shapes and dtypes, observations inside the space, seeding
(same seed -> same episode, another seed -> other noise), and truncation at the scenario's end."""
import math

import numpy as np
import pytest

import trackbench as tb
from conftest import CIRCLE_POLAR


def scenario(duration_s=1.0, noise=0.0):
    return tb.load_scenario(str(CIRCLE_POLAR), overrides={"duration_s": duration_s, "noise.pose_xy_std_m": noise})


def rollout(env, seed, steps, action=(0.03, 0.03)):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(np.array(action))
        out.append(obs)
    return np.array(out)


@pytest.mark.parametrize("action", ["twist", "wheels"])
def test_spaces_have_the_documented_shapes_and_dtypes(action):
    env = tb.TrackingEnv(scenario(), action=action)
    assert env.observation_space.shape == (7,) and env.observation_space.dtype == np.float32
    assert env.action_space.shape == (2,) and env.action_space.dtype == np.float64
    assert np.all(env.action_space.low < env.action_space.high)
    assert env.action_space.contains(env.action_space.sample())
    if action == "wheels":
        assert env.action_space.high[0] == scenario().max_wheel_speed_radps


def test_reset_and_step_return_what_gymnasium_specifies():
    env = tb.TrackingEnv(scenario())
    obs, info = env.reset(seed=0)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == (7,)
    assert isinstance(info, dict)
    assert env.observation_space.contains(obs)
    result = env.step(env.action_space.sample())
    assert len(result) == 5
    obs, reward, terminated, truncated, info = result
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert isinstance(reward, float)
    assert isinstance(terminated, bool) and isinstance(truncated, bool)
    assert isinstance(info, dict)
    env.close()


def test_the_first_observation_is_the_robot_frame_error_and_reference():
    # Start (1, 0) heading 0; reference at (1, 0) heading pi/2, v = omega = 2 pi / 200.
    obs, _ = tb.TrackingEnv(scenario()).reset()
    v_ref = 2 * math.pi / 200
    np.testing.assert_allclose(obs, [0, 0, math.pi / 2, 0, 0, v_ref, v_ref], atol=1e-6)


def test_reward_is_minus_the_squared_true_error():
    env = tb.TrackingEnv(scenario(), heading_weight=0.5)
    env.reset()
    _, reward, _, _, info = env.step([0.0, 0.0])
    e = info["error"]
    assert reward == pytest.approx(-(e.ex**2 + e.ey**2) - 0.5 * e.heading**2)
    assert e.heading == pytest.approx(math.pi / 2, abs=1e-3)


def test_the_same_seed_gives_the_same_episode_and_another_seed_other_noise():
    env = tb.TrackingEnv(scenario(noise=0.01))
    a, b, c = rollout(env, 1, 30), rollout(env, 1, 30), rollout(env, 2, 30)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    # Without noise the seed changes nothing.
    quiet = tb.TrackingEnv(scenario())
    assert np.array_equal(rollout(quiet, 1, 10), rollout(quiet, 2, 10))


def test_the_episode_is_truncated_at_the_scenarios_end():
    env = tb.TrackingEnv(scenario(duration_s=0.5))  # 50 ticks
    env.reset(seed=0)
    steps, truncated, terminated = 0, False, False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step([0.01, 0.0])
        steps += 1
    assert steps == 50 and truncated and not terminated
    assert info["t"] == pytest.approx(0.5)
    assert env.observation_space.contains(obs)
    with pytest.raises(RuntimeError):
        env.step([0.0, 0.0])
    env.reset()  # a new episode after the end
    env.step([0.0, 0.0])


def test_max_episode_steps_truncates_early_and_reset_abandons_the_episode():
    env = tb.TrackingEnv(scenario(), max_episode_steps=10)
    env.reset(seed=0)
    flags = [env.step([0.0, 0.0])[3] for _ in range(10)]
    assert flags == [False] * 9 + [True]
    obs, _ = env.reset(seed=0)
    assert obs.shape == (7,)
    env.close()


def test_a_twist_action_drives_the_robot_as_the_same_twist_from_a_controller():
    # Holding v = 0.05 m/s, omega = 0 for 1 s: the record's commanded twist is the action.
    env = tb.TrackingEnv(scenario())
    env.reset()
    for _ in range(100):
        *_, info = env.step([0.05, 0.0])
    assert info["record"].twist_cmd.v == pytest.approx(0.05, abs=1e-12)
    assert info["record"].pose.x > 1.0 + 0.02  # it moved along world x


def test_actions_outside_the_space_are_clipped_and_bad_ones_refused():
    env = tb.TrackingEnv(scenario(), action="wheels")
    env.reset()
    *_, info = env.step([1e6, -1e6])
    assert info["record"].wheels_cmd.left == env.action_space.high[0]
    with pytest.raises(ValueError):
        env.step([math.nan, 0.0])
    with pytest.raises(ValueError):
        env.step([1.0])
