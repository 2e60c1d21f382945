"""``SnakePathFollowing-v0``: an underwater snake robot follows a straight path.

The single env and the native vector envs (SB3 ``VecEnv`` for training, Gymnasium
``VectorEnv`` for ``gymnasium.make_vec``) share one batched task
(:class:`envs.snake.task.SnakePathTask`, the step skeleton of :mod:`envs.common.task`) over a
snake simulator (:class:`envs.snake.simulator.SnakePhysics`); see :mod:`envs.common.vec_env`.
"""

from __future__ import annotations

from envs.common.vec_env import BatchedTaskEnv, BatchedTaskVecEnv, BatchedTaskVectorEnv
from envs.snake.task import SnakePathTask, SnakeTaskConfig


class SnakePathFollowingEnv(BatchedTaskEnv):
    """Straight-path following with an underwater snake robot (Kelasidi et al., RAM 2016).

    ## Description
    An n-link snake robot (default: the 9-link Mamba with identified coefficients) swims in
    the horizontal plane under the fluid model of RAM (5)-(16) (``docs/snake.md``). Its joints
    track the sinusoidal gait RAM (17) through the feedback-linearizing controller RAM (20). The agent steers by the joint offset phi_0 (and, optionally, modulates the gait
    frequency omega and amplitude alpha), as the LOS guidance law of RAM does. The path is a
    straight line (default the x axis). Optionally each episode carries a commanded path speed
    v* to hold (the gait-modulation track, ``docs/tasks.md#gait-modulation``).

    ## Action space
    ``Box(-1, 1, (k,), float32)``, normalized, piecewise constant over ``control_period``.

    | mode (``action_mode``) | index | meaning | physical value |
    |---|---|---|---|
    | ``gait`` | 0 | joint offset phi_0 | ``a * phi0_max_deg`` |
    | ``joint`` | 0..n-2 | per-joint offsets added to the gait pattern | ``a_i * joint_offset_max_deg`` |
    | either, if ``modulate_frequency`` | after the offsets | gait frequency omega | mid + a * half of ``omega_range_deg_s`` |
    | either, if ``modulate_amplitude`` | after omega | gait amplitude alpha (joint i: alpha g(i, n)) | mid + a * half of ``alpha_range_deg`` |
    | either, if ``modulate_wave`` | last three (with omega and alpha: low-pass filtered over ``gait_time_constant``, default off) | lag delta; amplitude taper; lag taper (``envs.snake.gait.tapered_wave``) | mid + a * half of ``delta_range_deg``; a * ``amplitude_taper_max_deg``; a * ``lag_taper_max_deg`` (at the head end) |

    ## Observation space
    ``Box(-10, 10, (5 + 2(n-1) + 2 + k (+ 2),), float32)``; for the default (n = 9, gait mode)
    24; a commanded speed adds the last two fields.
    Its structure is declared: ``env.observation_layout`` (an
    :class:`envs.common.observation.ObservationLayout`) maps each name below to its slice and
    decodes it (``layout.value(obs, "heading_error")`` gives radians); read observations
    through it rather than by index. ``observation_fields`` (a list of the names below; default
    all) keeps only those fields, in this order (``docs/envs.md#observations``).

    | field (``observation_layout``) | index | observation | encoding |
    |---|---|---|---|
    | ``cross_track_error`` | 0 | p_y, path frame, left positive | / 1 m |
    | ``heading_error`` | 1, 2 | theta_bar - path angle | sin, cos |
    | ``gait_phase`` | 3, 4 | phase of the gait | sin, cos |
    | ``joint_angles`` | 5 .. n+3 | phi_i = theta_i - theta_{i+1} (link 1 = tail) | rad |
    | ``joint_rates`` | n+4 .. 2n+2 | joint rates | / 2 rad/s |
    | ``path_velocity`` | 2n+3, 2n+4 | CM velocity along and across the path | / 0.2 m/s |
    | ``previous_action`` | 2n+5 .. | previous action (clipped) | as sent |
    | ``commanded_speed`` (with a command) | second to last | commanded path speed v* | / 0.2 m/s |
    | ``filtered_path_speed`` (with a command) | last | CM speed along the path, filtered over one gait period (below) | / 0.2 m/s |
    | ``cross_track_integral`` (only when named in ``observation_fields``) | after the command | integral of p_y b^2 / (b^2 + p_y^2), b = ``cross_track_integral_band`` (0.3 m), within +-30 m s (``docs/envs.md#observations``) | / 3 m s |
    | ``speed_error_integral`` (only when named, with a command) | last | integral of (v_f - v*) / v* b^2 / (b^2 + p_y^2), b = ``speed_integral_band`` (0.1 m), within +-``speed_integral_limit`` (2 s) | / 1 s |

    ## Rewards
    Per step, summed; each term is in ``info["reward_terms"]``.

    | term | value | weight argument |
    |---|---|---|
    | ``progress`` | along-track distance gained this step [m] | ``progress_weight`` (10) |
    | ``cross_track`` | -abs(p_y) * control_period [m s] | ``cross_track_weight`` (1) |
    | ``heading`` | -(1 - cos heading error) * control_period [s] | ``heading_weight`` (0.1) |
    | ``energy`` | -actuator energy sum abs(u_i phi_dot_i) dt this step [J]; with ``energy_reference_speed`` v_e and a command, times v_e / v* (energy per metre of commanded travel, priced as at v_e) | ``energy_weight`` (0.02) |
    | ``action_rate`` | -sum((a_t - a_{t-1})^2) * control_period, a the normalized action [s] | ``action_rate_weight`` (0) |
    | ``out_of_band`` | -control_period if abs(p_y) > ``convergence_band``, else 0 [s]: prices the convergence time itself | ``out_of_band_weight`` (0) |
    | ``on_path`` | +exp(-(p_y / ``on_path_width``)^2) * control_period [s] (width 0.05 m): a bonus that is steep within centimetres of the path, where the linear ``cross_track`` term gives a policy little to resolve | ``on_path_weight`` (0) |
    | ``speed`` (with a command only) | -abs(v_f - v*) * control_period [m], v_f the filtered along-path speed (divided by v* with ``relative_speed_error``) | ``speed_weight`` (20) |
    | ``corridor`` | -1 on the step that leaves the corridor (abs(p_y) > ``corridor_half_width``): without it, leaving ends the episode's costs, which pays when they run at tens per second (see docs/learning.md#mirror-symmetric-policies-and-the-corridor-exit) | ``corridor_penalty`` (0: off) |
    | divergence | -``divergence_penalty`` (10) replaces the sum on the diverging step | - |

    ## Starting state
    At rest, all joint angles zero, CM at along-track 0. ``scenario`` picks one of the six
    trials of RAM (docs/snake.md) (``lateral-parallel-0.89``, ``lateral-parallel-1.8``,
    ``eel-parallel-1.7``, ``eel-parallel-0.98``, ``lateral-toward-1.9``, ``eel-toward-1.97``),
    which also sets the gait; otherwise the cross-track offset is uniform in
    ``start_offset_range`` on a random side and the heading error uniform within
    ``+-start_heading_max_deg``, plus a random current of magnitude uniform in
    [``random_current_min``, ``random_current_max``] and uniform direction. All random
    draws come from the generator seeded by ``reset(seed=...)``.

    ## Episode end
    | condition | result | ``info`` flag |
    |---|---|---|
    | ``max_episode_seconds`` elapsed | truncated | - |
    | non-finite state, CM speed > ``max_speed`` or link rate > ``max_link_rate`` | terminated | ``diverged`` |
    | abs(p_y) > ``corridor_half_width`` | terminated | ``left_corridor`` |
    | a NaN or inf action (vector envs only; the single env raises ``ValueError``) | truncated, reward 0 | ``invalid_action`` |

    On the last step ``info["episode_metrics"]`` holds the episode metrics: duration, mean
    abs cross-track, convergence time (``convergence_band``; None if not converged), forward
    speed along the path, energy, energy per metre, converged, diverged. No NaN reaches the agent:
    a diverged robot returns its previous observation; in a vector env a robot with an invalid
    action holds its previous action for that step.

    ## Info (every step)
    ``time`` [s], ``position`` (CM, world) [m], ``along_track``, ``cross_track_error`` [m],
    ``heading_error`` [rad], ``forward_velocity`` (RAM (4)) [m/s], ``mean_power`` over the
    step [W], ``energy`` since reset (the episode's account: 0 for a diverging step) [J],
    ``joint_offset`` (mean commanded offset) [rad], ``omega`` [rad/s], ``alpha`` [rad] (with
    ``modulate_amplitude``), ``delta``, ``amplitude_taper``, ``lag_taper`` [rad] (with
    ``modulate_wave``), ``commanded_speed`` and ``filtered_path_speed`` [m/s] (with a
    command), ``reward_terms``,
    ``diverged``, ``left_corridor``, ``invalid_action``; plus ``episode_metrics`` on the last
    step; with fluid randomization, ``fluid_coefficients`` (this episode's drawn
    ``{"C_f": ..., "C_D": ..., "C_A": ...}``).

    ## Commanded path speed (gait-modulation track)
    Off by default (no field, term or info key, and the episodes are as without it). With
    ``commanded_speed_range = (lo, hi)`` [m/s] every episode draws v* uniformly in it from the
    episode generator, after every other draw (start, fluid coefficients: they do not change);
    ``commanded_speed`` [m/s] fixes v* (evaluation; it wins over a range). The speed signal
    v_f is an exponential moving average of each step's mean along-path CM speed with the time
    constant of one gait period, v_f += (1 - exp(-control_period omega / 2 pi)) (v - v_f),
    from 0 at rest: the raw speed swings by ~15 % over a gait cycle, v_f by ~1 %. The episode
    metrics gain ``speed_error_frac`` and the steady-state speed and energy per metre
    (``docs/metrics.md``); ``python -m baselines.gait_sweep`` measures the best sinusoidal
    gait at each speed.

    | argument | default | meaning |
    |---|---|---|
    | ``commanded_speed_range`` | None (off) | (lo, hi), 0 < lo < hi <= 1 m/s: v* drawn per episode |
    | ``commanded_speed`` | None (off) | v* in (0, 1] m/s for every episode |
    | ``speed_weight`` | 20 | weight of the ``speed`` term |
    | ``relative_speed_error`` | False | the ``speed`` term prices abs(v_f - v*) / v* instead |
    | ``energy_reference_speed`` | None | v_e [m/s]: the ``energy`` term's weight is ``energy_weight`` v_e / v*, so every v* pays the same per metre of commanded travel (a weight per joule charges the fast gaits' power, which grows faster than their speed); None: per joule |

    ## Fluid randomization (domain randomization, analytic physics)
    At every reset each robot draws its fluid coefficients from its episode generator (after
    its start state, so the starts do not change), and swims with them for the episode
    (``envs/snake/randomization.py``, ``docs/envs.md``).

    | argument | default | draw |
    |---|---|---|
    | ``fluid_randomization`` | 0 (off) | C_f, C_D, C_A of the robot each times an independent uniform factor in [1 - s, 1 + s], s <= 0.5 (RAM's model-vs-robot spread is about 0.15) |
    | ``fluid_fit`` | None (off) | multivariate normal with the estimate and covariance of an identification result file (the ``--json`` output of ``python -m envs.snake.identify``, docs/identification.md); needs ``fluid_randomization`` 0 |

    ## Arguments
    Every field of :class:`envs.snake.task.SnakeTaskConfig` is a keyword argument (units in
    the names): robot (``gait``, ``alpha_deg``, ``omega_deg_s``, ``delta_deg``, ``preset``,
    ``params`` overrides of :class:`envs.snake.params.SnakeParams`, ``physics`` ``"analytic"``
    (default) or ``"mujoco"`` (``docs/mujoco.md``), and for the analytic physics ``joint_mode``
    pfl/torque, ``integrator``, ``dt``, ``fluid_randomization``, ``fluid_fit``), actions (``action_mode``, ``modulate_frequency``,
    ``omega_range_deg_s``, ``modulate_amplitude``, ``alpha_range_deg``, ``modulate_wave``,
    ``delta_range_deg``, ``amplitude_taper_max_deg``, ``lag_taper_max_deg``,
    ``gait_time_constant``, ``phi0_max_deg``,
    ``joint_offset_max_deg``, ``control_period``), ``observation_fields`` (and
    ``cross_track_integral_band``, ``speed_integral_band``, ``speed_integral_limit``), commanded speed
    (``commanded_speed_range``, ``commanded_speed``), path
    (``path_angle_deg``, ``path_offset``), starts (``scenario``, ``start_offset_range``,
    ``start_heading_max_deg``, ``current``, ``random_current_max``, ``random_current_min``), ends
    (``max_episode_seconds``, ``corridor_half_width``, ``max_speed``, ``max_link_rate``,
    ``convergence_band``) and reward weights; plus ``render_mode`` (None or ``"rgb_array"``).
    Every number is checked (finite, in range; ``control_period`` <= 1 s, ``dt`` in
    [1e-4 s, control_period], ``max_episode_seconds`` <= one day); an error message starts with
    the argument's name (``params.n must be ...`` for a nested one).

    ## Attributes
    ``config`` (the :class:`envs.snake.task.SnakeTaskConfig`, what the baselines read),
    ``observation_layout``, ``control_period`` [s]; ``config.path()`` is the path
    (:class:`envs.common.path.Segment`). ``env.spec`` round-trips: ``gym.make(env.spec)``.

    ```python
    import gymnasium as gym
    import envs  # registers the ids
    env = gym.make("SnakePathFollowing-v0", scenario="lateral-toward-1.9")
    venv = gym.make_vec("SnakePathFollowing-v0", 16, vectorization_mode="vector_entry_point")
    ```
    """

    config_cls = SnakeTaskConfig
    task_cls = SnakePathTask


class SnakePathFollowingVecEnv(BatchedTaskVecEnv):
    """``num_envs`` snake robots stepped in one call of the batched dynamics (an SB3 VecEnv).

    Same arguments, spaces, rewards and episodes as :class:`SnakePathFollowingEnv`; episodes
    reset automatically (SB3 convention: ``info["terminal_observation"]``); a NaN or inf action
    ends that robot's episode with ``info["invalid_action"]``.
    """

    config_cls = SnakeTaskConfig
    task_cls = SnakePathTask


class SnakePathFollowingVectorEnv(BatchedTaskVectorEnv):
    """``num_envs`` robots in one batched task as a ``gymnasium.vector.VectorEnv``.

    What ``gymnasium.make_vec("SnakePathFollowing-v0", num_envs, vectorization_mode="vector_entry_point")``
    returns; same arguments as the single env, auto-reset in the same step (see
    :class:`envs.common.vec_env.BatchedTaskVectorEnv`).
    """

    config_cls = SnakeTaskConfig
    task_cls = SnakePathTask
