# PPO learns a correction to the LQR with tuned gains for the batoid under sensing (issue 12;
# docs/sensing.md#a-residual-on-tuned-lqr): batoid_sensing_residual_ppo.yaml (with its earlier 16
# robots per update) with the residual's base the LQR of baselines/tuned/sensing/lqr-tuned.json
# (design speed 0.22 m/s instead of the thesis's 0.15; docs/controllers.md#batoid-under-sensing-lqr)
# on the EKF's estimate:
#   action = clip(LQR_tuned(observation) + 0.5 * agent(observation), -1, 1)   (agents/residual.py)
# The gains file's path is relative to the repository root (read from there when the working
# directory has no such file).
# STATUS (seeds 0-4, evaluated and aggregated as batoid_sensing_residual_ppo.yaml; against the
# tuned LQR with configs/targets/batoid_sensing_tuned.yaml): mean over seeds [95 % t interval]
#   x tuned LQR's:  overshoot 0.35 [0.27, 0.44] (courses), 0.44 [0.40, 0.48] (random): met;
#                   energy 0.78 [0.71, 0.86], 0.74 [0.60, 0.87]: met;
#                   time 0.97 [0.88, 1.07], 0.96 [0.86, 1.07]: not resolved
#   x thesis LQR's: overshoot 0.53 [0.40, 0.66], 0.51 [0.47, 0.56]: not resolved; energy 0.62,
#                   0.61: met; time 0.63, 0.56: met
#   completed 296 of 300 and 98 of 100 (missed: 6 corridor exits); line 0.24 m (missed)
# Training: 1M steps, 334 s alone on 2 cores with the EKF's tangent Jacobian (396 s with central
# differences; seed 0 retrained from the config file, which does not reproduce the shipped
# weights, docs/sensing.md#a-residual-on-tuned-lqr), 635-1,337 s with three or four runs sharing
# them (central differences).
experiment:
  name: batoid_sensing_residual_tuned_ppo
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
  residual: lqr                     # the agent corrects LQR's action (on the estimate) ...
  residual_gains: baselines/tuned/sensing/lqr-tuned.json   # ... with the tuned gains
  residual_scale: 0.5               # a correction of up to half the action range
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
  total_timesteps: 1000000          # 370-430 s on 2 cores (two runs at once: ~380 s each)
  checkpoint_interval: 250000
  eval_interval: 250000
  eval_scenarios: null
  device: cpu
