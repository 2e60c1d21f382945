# SAC learns waypoint following for the batoid under sensing (issue 12: "PPO; SAC for one").
# The env of batoid_sensing_ppo.yaml (sensors, EKF, actuator errors; the policy observes the
# estimate) with round 2's reward (docs/sensing.md#what-was-tried): overshoot_weight 4 (the
# corner term) and whole-course training episodes (max_episode_seconds null: the env's
# 60 s + 10 s per metre, the evaluation's limit); progress_weight stays 10.
# Updates per sample: SB3 (2.9, off_policy_algorithm.py) collects train_freq steps of every
# env (n_envs samples each), then does gradient_steps updates, so n_envs 8, train_freq 1,
# gradient_steps 1 is one update of a 256-sample batch per 8 samples (batoid_sac.yaml: one per
# sample, ~110 steps/s). Measured here: 350 steps/s on the shared 2 cores, so 10 min of
# training is ~200k steps (total_timesteps).
# STATUS (2026-12-15): seeds 0-1 only (seed 0: 207k steps in 592 s, stopped by SIGINT at
# 10 min; seed 1: these 200k in 474 s), each evaluated with evaluate.py --run RUN --suite
# courses-sensing --episodes 20, aggregated by python -m evaluation.seeds --targets
# configs/targets/batoid_sensing.yaml; against LQR on the estimate, mean over the 2 seeds:
#   completed 0.94 (0.97, 0.92; LQR 0.85)               target 1: missed
#   overshoot 0.82x (0.46, 1.18) LQR's (0.75 vs 0.91 m) <= 0.5: not resolved
#   energy 0.75x (0.80, 0.71) (4.00 vs 5.30 J/m)        <= 0.9: not resolved
#   time to finish 0.76x [0.67, 0.85] (146 vs 192 s)    <= 1: met
# The policy SPINS: 3-22 net revolutions per course while drifting along the legs (a
# model exploit of small yaw drag and quasi-steady thrust), so these numbers are no claim
# about a swimming robot. randomized-sensing, line-headings-sensing and seeds 2-4 not run.
# No pretrained run (3 MB). docs/sensing.md#sac-under-sensing. Its successor, which does not
# spin: batoid_sensing_residual_sac.yaml (SAC correcting LQR).
experiment:
  name: batoid_sensing_sac
  seed: 0
env:
  id: BatoidWaypoint-v0
  kwargs:
    course: random
    action_mode: gait
    control_period: 0.25
    max_episode_seconds: null       # whole courses (batoid_sensing_ppo.yaml: 120 s)
    start_offset_range: [0.5, 1.5]
    start_heading_max_deg: 60.0
    sensors: true                   # GPS/IMU/encoder defaults of docs/sensing.md, EKF
    actuator_errors: true
    energy_weight: 0.45
    cross_track_weight: 2.0
    corridor_penalty: 50.0
    overshoot_weight: 4.0           # the corner term (0 in batoid_sensing_ppo.yaml)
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
  total_timesteps: 200000           # ~10 min wall on 2 shared cores (350 steps/s)
  checkpoint_interval: 50000
  eval_interval: 1000000            # none during the run (the summary evaluates the final model)
  eval_scenarios: null
  device: cpu
