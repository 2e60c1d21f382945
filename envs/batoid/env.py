"""``BatoidWaypoint-v0``: a soft batoid robot follows a waypoint course at the water surface.

The single env and the native vector envs (SB3 ``VecEnv`` for training, Gymnasium
``VectorEnv`` for ``gymnasium.make_vec``) share one batched task
(:class:`envs.batoid.task.BatoidWaypointTask`, the step skeleton of :mod:`envs.common.task`)
over :class:`envs.batoid.simulator.BatoidSimulator`; see :mod:`envs.common.vec_env`.
"""

from __future__ import annotations

import numpy as np

from envs.batoid.task import BatoidTaskConfig, BatoidWaypointTask
from envs.common.vec_env import BatchedTaskEnv, BatchedTaskVecEnv, BatchedTaskVectorEnv


class BatoidWaypointEnv(BatchedTaskEnv):
    """Waypoint following with the soft batoid robot of Cloitre (MIT 2013).

    ## Description
    The 3-DOF surface model of Cloitre 2013, sec. 2.4.1 (surge, sway, yaw; mass 6.6 kg +
    2.5 kg added, small drag areas; ``docs/batoid.md``) is pushed by its two pectoral fins. In
    ``gait`` mode the agent sets each fin's flapping amplitude and frequency, turned into
    thrust by the calibrated fin thrust map (:mod:`envs.batoid.thrust`; thrust falls with surge
    speed, top speed 0.21 m/s); in ``force`` mode it requests fin forces, which the map turns
    into gaits (so both modes have the fins' limits). The course is a chain of straight legs;
    the robot switches to the next leg when it passes the current end waypoint's normal line
    or enters its acceptance circle. The robot carries its momentum through turns (drag
    time constant ~10 s), so corners must be anticipated.

    ## Action space
    ``Box(-1, 1, (k,), float32)``, normalized, held over ``control_period``.

    | mode (``action_mode``) | k | meaning | physical value |
    |---|---|---|---|
    | ``gait`` | 4 | [A_L, f_L, A_R, f_R] | A = (a+1)/2 * ``max_amplitude_deg``; f from ``frequency_range_hz`` |
    | ``force`` | 2 | [F_L, F_R] | F = (a+1)/2 * ``max_force`` [N] per fin, realized by the gait the thrust map inverts it to at the current surge (at most what the fin can give there) |

    ## Observation space
    ``Box(-10, 10, (11 + k [+ 1] [+ 4],), float32)``, declared by ``env.observation_layout`` (an
    :class:`envs.common.observation.ObservationLayout`: names -> slices, decoding):

    | field (``observation_layout``) | index | observation | encoding |
    |---|---|---|---|
    | ``cross_track_error`` | 0 | to the current leg (left positive) | / 1 m |
    | ``heading_error`` | 1, 2 | psi - leg direction | sin, cos |
    | ``body_velocity`` | 3, 4 | body-frame surge and sway velocity | / 0.2 m/s |
    | ``yaw_rate`` | 5 | yaw rate | / 0.2 rad/s |
    | ``waypoint_distance`` | 6 | distance to the next waypoint | / 10 m |
    | ``waypoint_bearing`` | 7, 8 | bearing to the next waypoint, relative to the heading | sin, cos |
    | ``next_turn`` | 9, 10 | turn at the next waypoint (0 on the last leg) | sin, cos |
    | ``previous_action`` | 11 .. | previous action (clipped) | as sent |
    | ``cross_track_integral`` (``cross_track_integral=True``) | after ``previous_action`` | I = sum over steps of T e b^2 / (b^2 + e^2) on the current leg [m s], e the cross-track error at each step's end, b = ``cross_track_integral_band`` (0.3 m): ~ the integral of e near the leg, at most b / 2 per second far from it (the snake's soft anti-windup, ``docs/envs.md``); 0 at reset and at every leg switch; within +-30 m s | / 3 m s |
    | ``fin_gait_error`` (``fin_error_estimate=True``) | next, 4 | per fin (L, R) the relative amplitude and frequency error [e_A, e_f] of the achieved gait, least squares over the episode's steps: e = sum c (m - c) / (p + sum c^2), c commanded, m read, p a small prior ((2 deg)^2, (0.1 Hz)^2); 0 at reset | / 0.1 |

    The two extras (off by default: the observation is then the 11 + k features above) give a
    memoryless policy the memory it lacks against the per-episode actuator errors: an integral
    action, or the errors themselves. Under sensing both use what the robot knows: the
    estimated cross-track error on the estimate's legs, and the flapper encoders' readings (the
    true achieved gait without sensing).

    ## Sensing (``sensors``, off by default)
    With ``sensors=True`` (or a mapping of :class:`envs.batoid.sensors.SensorConfig` overrides,
    e.g. ``{"gps_noise_std": 1.0}``) the robot knows only what its sensors tell it
    (``docs/sensing.md``): after every step GPS fixes (1 Hz, 0.5 m, dropouts), IMU heading,
    yaw rate and body-frame acceleration with drifting biases, and flapper encoders reading
    the achieved gait are sampled from the true state, and an EKF (``estimator="ekf"``, the
    only one, :mod:`envs.batoid.ekf`) fuses them. The observation is then the same layout
    computed from the *estimate*, with the legs switched on the estimated position (a second
    course tracker); rewards, episode ends, ``info`` quantities and metrics stay on the true
    state. ``actuator_errors`` (None by default) is then on unless set to False. The sensors
    draw from a stream spawned from the reset seed, so the course, start and actuator errors
    are those of the env without sensors. ``gps_rate_hz`` must be <= 1 / ``control_period``.

    | argument | values | effect |
    |---|---|---|
    | ``sensors`` | False (default), True, {SensorConfig field: value} | sensing off / on with the defaults / on with overrides |
    | ``estimator`` | ``"ekf"`` | the state estimator under sensing |
    | ``estimate_switch_margin`` | 0 (default) or a margin [m] | the estimate's legs switch only this far past a waypoint's normal line or this much inside its acceptance circle (``switch_margin`` of :class:`envs.common.path.CourseBatch`), so that the true robot has switched too; the truth's rule is unchanged |
    | ``estimate_margin_on_line`` | True (default), False | False: the margin shrinks the acceptance circle only, and the normal line switches as the truth's does |
    | ``estimate_margin_sigmas`` | 0 (default) or k | the margin becomes ``estimate_switch_margin`` + k sigma at every step, sigma the estimate's position standard deviation on its worst axis (``SensedState.position_sigma``): wider while the filter is unsure (after GPS dropouts), narrower after fixes |
    | ``estimate_margin_sigmas_range`` | None (default) or [lo, hi] | k drawn per episode, uniform in [lo, hi], in place of ``estimate_margin_sigmas`` (seeded from the reset seed): a training distribution in which the estimate's legs switch late as well as on time |
    | ``actuator_errors`` | None (default), True, False | the 4 % / 8 % gait errors of Cloitre 2013; None: on with sensing, off without |

    ## Rewards
    Per step, summed; each term is in ``info["reward_terms"]``.

    | term | value | weight argument |
    |---|---|---|
    | ``progress`` | distance gained along the course [m] | ``progress_weight`` (10) |
    | ``cross_track`` | -abs(cross-track) * control_period [m s] | ``cross_track_weight`` (1) |
    | ``overshoot`` | -(distance from the two legs of the corner at the current leg's start) * control_period [m s], from the switch to the leg until the robot is back on it (within 0.25 m, at least 0.25 m along it: the corner overshoot metric's window, whose maximum this distance is; :func:`envs.common.metrics.corner_excursion`); 0 on the first leg | ``overshoot_weight`` (0: off) |
    | ``time`` | -control_period [s] on every step: a price on slow swimming | ``time_weight`` (0: off) |
    | ``action_rate`` | -sum((a_t - a_{t-1})^2) * control_period, a the normalized action (under ``env.residual`` the sum of base and correction the fins receive) [s]: a price on fin commands that switch from step to step | ``action_rate_weight`` (0: off) |
    | ``energy`` | -input energy of both flappers this step [J] (cycle-mean input power of the commanded gait, :mod:`envs.batoid.actuator`, tabulated; force mode: the gait the thrust map inverts the forces to) | ``energy_weight`` (0.01) |
    | ``completion`` | 1 on the step that completes the course | ``completion_bonus`` (10) |
    | ``corridor`` | -1 on the step that leaves the corridor (abs(cross-track) > ``corridor_half_width``, not completed) | ``corridor_penalty`` (0: off) |
    | divergence | -``divergence_penalty`` (10) replaces the sum on the diverging step | - |

    With negative terms outweighing the progress (a large ``energy_weight`` or
    ``cross_track_weight``), ending an episode early pays; ``corridor_penalty`` makes leaving
    the corridor to end it cost (``configs/batoid_sensing_ppo.yaml``).

    ## Starting state
    At rest, ``start_cross_track`` (1 m) off the first leg and ``start_heading_deg`` (45 deg)
    off its direction, for the named courses ``line``, ``square``, ``zigzag``
    (:mod:`envs.batoid.courses`); for ``course="random"`` (2-4 legs of 3-10 m, turns up to
    120 deg) the course and the start (offset in ``start_offset_range`` on a random side,
    heading within ``+-start_heading_max_deg``) are drawn from the generator seeded by
    ``reset(seed=...)`` (``random_start`` forces either behaviour; a custom ``waypoints`` course has fixed starts by default).

    ## Episode end
    | condition | result | ``info`` flag |
    |---|---|---|
    | last waypoint reached | terminated | ``completed`` |
    | non-finite state or speed > ``max_speed`` | terminated | ``diverged`` |
    | abs(cross-track) > ``corridor_half_width`` | terminated | ``left_corridor`` |
    | ``max_episode_seconds`` elapsed (default 60 s + 10 s per metre of course) | truncated | - |
    | a NaN or inf action (vector envs only; the single env raises ``ValueError``) | truncated, reward 0 | ``invalid_action`` |

    On the last step ``info["episode_metrics"]``: duration, mean and max abs cross-track,
    convergence time (``convergence_band``), speed along the course, energy, energy per metre
    made good along the course, completed, time to finish (None if not), diverged, and the
    true robot's corner overshoot (:func:`envs.common.metrics.corner_overshoot`) averaged over
    the corners it reached (``mean_corner_overshoot_m``) and at its worst corner
    (``max_corner_overshoot_m``; both None without a corner reached). No NaN reaches the agent.

    ## Info (every step)
    ``time``, ``position`` [m], ``cross_track_error``, ``heading_error``, ``along_track``
    (course progress), ``forward_velocity`` (surge) [m/s], ``segment``, ``fin_forces`` [N],
    ``fin_amplitudes`` [rad], ``fin_frequencies`` [Hz], ``mean_power`` [W], ``energy`` [J],
    ``reward_terms``, ``completed``, ``diverged``, ``left_corridor``, ``invalid_action``.
    Under sensing also ``estimate`` (the EKF's body state [x, dx, y, dy, psi, dpsi], ground
    frame), ``estimate_covariance_trace`` (trace of its 6x6 covariance, mixed units) and
    ``gps_valid`` (whether this step's sample had a fix).

    ## Arguments
    Every field of :class:`envs.batoid.task.BatoidTaskConfig` is a keyword argument: course
    (``course``, ``waypoints``, ``start_cross_track``, ``start_heading_deg``, ``random_start``,
    ``start_offset_range``, ``start_heading_max_deg``, ``acceptance_radius``), robot
    (``params`` overrides of :class:`envs.batoid.params.BodyParams`, ``drag_form``,
    ``flapper_form``, ``actuator_errors``), sensing (``sensors``, ``estimator``), actions (``action_mode``, ``max_amplitude_deg``,
    ``frequency_range_hz``, ``max_force``, ``control_period`` 0.25 s, ``dt`` 0.025 s), ends,
    reward weights and the observation extras (``cross_track_integral``,
    ``cross_track_integral_band``, ``fin_error_estimate``); plus ``render_mode`` (None or ``"rgb_array"``). Every number is checked
    (finite, in range; ``control_period`` <= 2 s, ``dt`` in [1e-4 s, control_period],
    ``max_episode_seconds`` None or <= one day); an error message starts with the argument's
    name (``params.m must be ...`` for a nested one).

    ## Attributes
    ``config`` (the :class:`envs.batoid.task.BatoidTaskConfig`: body parameters, gait bounds,
    action mode and force limit, what the LQR baseline reads), ``observation_layout``,
    ``control_period`` [s], ``course()`` (the current episode's waypoints, (N, 2) [m]).
    ``env.spec`` round-trips: ``gym.make(env.spec)``.
    """

    def course(self) -> np.ndarray:
        """The waypoints of the current episode's course, world frame, (N, 2) [m]."""
        return self.task.courses.course(0).copy()

    config_cls = BatoidTaskConfig
    task_cls = BatoidWaypointTask


class BatoidWaypointVecEnv(BatchedTaskVecEnv):
    """``num_envs`` batoids stepped in one call of the batched dynamics (an SB3 VecEnv)."""

    config_cls = BatoidTaskConfig
    task_cls = BatoidWaypointTask


class BatoidWaypointVectorEnv(BatchedTaskVectorEnv):
    """``num_envs`` robots in one batched task as a ``gymnasium.vector.VectorEnv``.

    What ``gymnasium.make_vec("BatoidWaypoint-v0", num_envs, vectorization_mode="vector_entry_point")``
    returns; same arguments as the single env, auto-reset in the same step (see
    :class:`envs.common.vec_env.BatchedTaskVectorEnv`).
    """

    config_cls = BatoidTaskConfig
    task_cls = BatoidWaypointTask
