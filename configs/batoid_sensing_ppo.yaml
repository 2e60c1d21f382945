# PPO learns waypoint following for the batoid under sensing (issue 12; the numbers, what was
# tried and why: docs/sensing.md#learning-under-sensing). Same task, network and PPO settings
# as batoid_ppo.yaml, plus:
# - sensors on: the policy observes the env's 11 + 4 features computed from the EKF's
#   estimate (GPS, IMU, encoders and the 3-DOF model fused, envs/batoid/ekf.py), with the legs
#   switched on the estimated position; rewards, ends and metrics stay on the true robot. The
#   estimate is the robot's own knowledge of its state and exactly the input the thesis's LQR
#   gets on `--suite courses-sensing` (LQRPolicy.act on the same observation), so the
#   comparison is of control laws, not of what they know. (Raw measurements with a memory
#   would need a recurrent policy and would make the policy relearn the filter.)
# - actuator errors on (4 % / 8 %, drawn per fin and episode; the default with sensing).
# - energy counts: energy_weight 0.45 per J (batoid_ppo.yaml: 0.01, negligible beside 10 per
#   metre of progress), cross_track_weight 2, and corridor_penalty 50 so that, with these
#   negative terms, leaving the corridor is no way to end a bad episode early.
# Results (2026-12-15; seeds 0-4, one at a time: train.py --config batoid_sensing_ppo --set
# experiment.seed=S; training 224-334 s wall, 225-235 s CPU per seed; each evaluated with
# evaluate.py --run RUN --suite courses-sensing --episodes 20 (and randomized-sensing
# --episodes 2, line-headings-sensing --episodes 10), aggregated by python -m evaluation.seeds
# --targets configs/targets/batoid_sensing.yaml): mean over seeds [95 % t interval] against
# LQR on the estimate on the same held-out episodes,
#   courses-sensing:    completed 0.88 [0.78, 0.98] (LQR 0.85)            target 1: missed
#                       overshoot 0.87 [0.54, 1.20] x LQR's (0.79 vs 0.91 m)  <= 0.5: missed
#                       energy 0.78 [0.61, 0.95] x (4.12 vs 5.30 J/m)     <= 0.9: not resolved
#                       time to finish 0.82 [0.73, 0.91] x (158 vs 192 s) <= 1: met
#   randomized-sensing: completed 0.95 (LQR 0.95); overshoot 0.71 [0.60, 0.82] x: missed;
#                       energy 0.69 [0.62, 0.76] x: met; time 0.75 [0.68, 0.82] x: met
#   line, +-45 deg:     steady mean |e| 0.43 [0.23, 0.64] m (LQR 0.31 m)  < 0.1 m: missed
# The square is where seeds disagree (completed 0.40-0.95); the energy saving is
# accelerate-and-coast, which the quasi-steady thrust map makes cheap. What was tried and why
# the misses: docs/sensing.md#learning-under-sensing. Round 2 (overshoot_weight 4, whole-course
# training episodes, progress_weight 20; seeds 0-2) finished more named courses (0.94) but
# overshot as much and saved less energy, so this config stays as it is (docs/sensing.md#what-was-tried).
# Round 3 (cross_track_integral, fin_error_estimate, estimate_switch_margin 0.2, overshoot_weight
# 4, whole-course episodes; seeds 0-4): completed 0.76 [0.37, 1.15] of the named courses, seeds
# from 0.23 to 1.00 (seed 1: every run, 0.35x LQR's overshoot), so not kept either
# (docs/sensing.md#round-3-memory-against-the-actuator-errors-a-price-on-time-not-kept).
experiment:
  name: batoid_sensing_ppo
  seed: 0
env:
  id: BatoidWaypoint-v0
  kwargs:
    course: random
    action_mode: gait
    control_period: 0.25
    max_episode_seconds: 120.0
    start_offset_range: [0.5, 1.5]
    start_heading_max_deg: 60.0
    sensors: true                   # GPS/IMU/encoder defaults of docs/sensing.md, EKF
    actuator_errors: true
    energy_weight: 0.45
    cross_track_weight: 2.0
    corridor_penalty: 50.0
  n_envs: 16
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  ppo:
    n_steps: 256
    batch_size: 512
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.995
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
train:
  total_timesteps: 1000000          # ~4-6 min wall on 2 shared cores (~230 s CPU, one thread)
  checkpoint_interval: 250000
  eval_interval: 250000
  eval_scenarios: null
  device: cpu
