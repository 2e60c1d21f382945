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
