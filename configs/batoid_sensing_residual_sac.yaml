# SAC learns a correction to the thesis's LQR for the batoid under sensing (issue 12: "PPO; SAC
# for one"; docs/sensing.md#sac-on-lqr). The env of batoid_sensing_residual_ppo.yaml (sensors,
# EKF, actuator errors; the policy and the LQR see the EKF's estimate; 120 s training episodes;
# no corner term) with the agent's action a correction added to LQR's:
#   action = clip(LQR(observation) + 0.5 * agent(observation), -1, 1)   (agents/residual.py)
# and a price on switching (action_rate_weight 1), against the chatter of SAC's stochastic
# actions. SAC's settings are batoid_sensing_sac.yaml's: 8 envs, one update of a 256-sample
# batch per 8 samples, 200k steps.
# STATUS: see docs/sensing.md#sac-on-lqr.
experiment:
  name: batoid_sensing_residual_sac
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
    action_rate_weight: 1.0         # per (change of the normalized action)^2 per second
  residual: lqr                     # the agent corrects LQR's action (on the estimate)
  residual_scale: 0.5               # a correction of up to half the action range
  n_envs: 8                         # 8 samples per update (gradient_steps 1)
  vectorization: native
  normalize:
    observation: true
    reward: false                   # SAC's entropy tuning prefers the raw reward scale
algo:
  name: sac
  net_arch: [256, 256]              # SB3's default for SAC
  sac:
    learning_rate: 3.0e-4
    buffer_size: 300000             # the whole run
    learning_starts: 5000
    batch_size: 256
    tau: 0.005
    gamma: 0.995
    train_freq: 1
    gradient_steps: 1               # per train_freq step of all 8 envs
    ent_coef: auto
train:
  total_timesteps: 200000
  checkpoint_interval: 50000
  eval_interval: 1000000            # none during the run (the summary evaluates the final model)
  eval_scenarios: null
  device: cpu
