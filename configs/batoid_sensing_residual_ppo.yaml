# PPO learns a correction to the thesis's LQR for the batoid under sensing (issue 12;
# docs/sensing.md#a-residual-on-lqr). batoid_sensing_ppo.yaml's task, reward, network and PPO
# settings (sensors, EKF, actuator errors on; the policy and the LQR see the EKF's estimate),
# with the agent's action a correction added to LQR's on the same observation:
#   action = clip(LQR(observation) + 0.5 * agent(observation), -1, 1)   (agents/residual.py)
# An untrained agent swims as LQR on the estimate does, so learning starts from the thesis's loop.
# STATUS (seeds 0-4, train.py --config batoid_sensing_residual_ppo --set experiment.seed=S; each
# evaluated with evaluate.py --run RUN --suite courses-sensing --episodes 20 --no-baseline (and
# randomized-sensing --episodes 2, line-headings-sensing --episodes 10), aggregated by
# python -m evaluation.seeds --targets configs/targets/batoid_sensing.yaml --reference <LQR's
# evaluate.py --controller lqr on the same suite>): mean over seeds [95 % t interval], x LQR's
#   courses-sensing:    completed 0.997 (299 of 300; LQR 0.85)     target 1: missed (1 run)
#                       overshoot 0.57 [0.33, 0.81] x (0.52 vs 0.91 m)  <= 0.5: not resolved
#                       energy 0.53 [0.48, 0.57] x (2.79 vs 5.30 J/m)   <= 0.9: met
#                       time to finish 0.69 [0.65, 0.72] x (132 vs 192 s) <= 1: met
#   randomized-sensing: completed 1.0 (LQR 0.95): met; overshoot 0.53 [0.43, 0.63] x: not
#                       resolved; energy 0.51 [0.47, 0.55] x: met; time 0.62 [0.58, 0.65] x: met
#   line, +-45 deg:     steady mean |e| 0.22 [0.18, 0.26] m (LQR 0.31 m)  < 0.1 m: missed
# Retrained from the current code (2026-12-23) the five seeds differ from the shipped ones,
# which came from other code or library versions (training itself is deterministic): 294 of
# 300 named-course runs (seed 0 leaves the corridor 6 times), overshoot 0.51 [0.46, 0.56] x,
# energy 0.53 x, time 0.68 x, random courses 100 of 100, line 0.22 m
# (docs/sensing.md#retrained-from-the-current-code).
# Training: 370-430 s on 2 cores (seed 4: 428 s; two runs of the same env cost sharing them:
# 370, 379 s), 761-772 s with three or four jobs sharing them (seeds 0-3). The energy
# saving is accelerate-and-coast with fin amplitudes switching 0-30 deg, which rests on the
# model's quasi-steady thrust (docs/sensing.md#a-residual-on-lqr).
experiment:
  name: batoid_sensing_residual_ppo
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
  residual: lqr                     # the agent corrects LQR's action (on the estimate)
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
