# SAC learns a correction to the thesis's LQR for the batoid under sensing (issue 12: "PPO; SAC
# for one"; docs/sensing.md#sac-on-lqr). The env of batoid_sensing_residual_ppo.yaml (sensors,
# EKF, actuator errors; the policy and the LQR see the EKF's estimate; 120 s training episodes;
# no corner term) with the agent's action a correction added to LQR's:
#   action = clip(LQR(observation) + 0.5 * agent(observation), -1, 1)   (agents/residual.py)
# and a price on switching (action_rate_weight 1), against the chatter of SAC's stochastic
# actions. SAC's settings are batoid_sensing_sac.yaml's: 8 envs, one update of a 256-sample
# batch per 8 samples, 200k steps.
# STATUS (seeds 0-4, train.py --config batoid_sensing_residual_sac --set experiment.seed=S; each
# evaluated on the three suites as batoid_sensing_residual_ppo.yaml, against LQR on the
# estimate on the same episodes; mean over seeds [95 % t interval], x LQR's):
#   courses-sensing:    completed 0.970 (291 of 300)                  target 1: missed
#                       overshoot 0.43 [0.38, 0.48] x (0.39 vs 0.91 m)  <= 0.5: met
#                       energy 0.50 [0.47, 0.53] x (2.66 vs 5.30 J/m)   <= 0.9: met
#                       time to finish 0.80 [0.72, 0.87] x (153 vs 192 s) <= 1: met
#   randomized-sensing: completed 0.96 (96 of 100): missed; overshoot 0.60 [0.44, 0.75] x:
#                       not resolved; energy 0.53 [0.45, 0.60] x: met; time 0.76 [0.69, 0.82] x: met
#   line, +-45 deg:     steady mean |e| 0.18 [0.15, 0.20] m (LQR 0.31 m)  < 0.1 m: missed
# Training: 498 s for 200k steps alone on the 2 cores with two torch threads (train.torch_threads
# 2: seed 0 reproduced the one-thread run's weights and evaluations bit for bit; one thread:
# 984 s, 961-1115 s for seeds 0-4 with two runs sharing the cores; with other jobs on
# the cores use --set train.torch_threads=1). SAC's 25,000 updates are the cost
# (benchmarks/bench_sac_update.py). Fewer updates lose the corner result: one per 16 samples
# (n_envs 16; seeds 0, 1: overshoot 0.93-0.94 m, the LQR's) and net_arch [64, 64] (270-328 s;
# five seeds: overshoot 0.50 [0.15, 0.84] x, 278 of 300).
# It does not spin (batoid_sensing_sac.yaml's policies do). Against the PPO residual: fewer
# corner overshoots, more failed runs (13 of 400 against 1), slower. No pretrained run (3.2 MB).
# docs/sensing.md#sac-on-lqr.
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
  torch_threads: 2                  # the updates on both cores: 498 s instead of 984 s alone
  checkpoint_interval: 50000
  eval_interval: 1000000            # none during the run (the summary evaluates the final model)
  eval_scenarios: null
  device: cpu
