# Steering track (issue 11): PPO sets only the joint offset phi_0 of the paper's lateral
# undulation (alpha 30 deg, omega 120 deg/s, delta 40 deg) -- exactly LOS's authority -- and is
# compared with paper-gain and tuned LOS (baselines/tuned/steering/) on held-out random starts:
#   .venv/bin/python evaluate.py --run runs/snake_steer_ppo/latest --suite randomized --episodes 20
# Five seeds and the claim over them (docs/learning.md, docs/results.md):
#   train.py --config configs/snake_steer_ppo.yaml --set experiment.seed=K   (K = 0..4)
#   evaluate.py --run <seed K's run> --suite randomized --episodes 20 --no-baseline --out EVAL_K
#   evaluate.py --controller los --gains baselines/tuned/steering/los-tuned.json \
#       --suite randomized --episodes 20 --out REF
#   python -m evaluation.seeds --targets configs/targets/snake_steer.yaml --reference REF EVAL_*
# Targets (configs/targets/snake_steer.yaml): converges in every episode, median convergence
# <= 0.75x paper LOS and < tuned LOS, steady mean |p_y| <= 0.02 m, energy per metre <= 1.05x LOS.
# RESULT (docs/results_seeds.md; 5 seeds x the same 200 held-out episodes; mean over seeds
# [95 % t interval]): converged 1000/1000 (met); median convergence 0.93x paper LOS [0.76, 1.10]
# (target 0.75x: missed) and 1.22x tuned LOS [1.00, 1.44] (target < 1: not resolved, every seed
# above 1); steady mean |p_y| 0.0185 m [0.006, 0.031] (target 0.02: not resolved, one seed
# 0.036 m); energy per metre 1.16x LOS [1.05, 1.27] (target 1.05x: not resolved). Seed 0 is
# pretrained/snake_steer_ppo (0.86x LOS, 0.0113 m, 1.18x the energy).
# How this config came about (reward terms, the observation cut, PPO's step size): docs/learning.md.
# Cost: 2M steps take 166 s on an idle 2-core machine (12.4k steps/s, measured from a fresh
# clone; the run reproduces seed 0's numbers), 317-805 s when 2-4 other training jobs share the
# cores (the five seeds).
experiment:
  name: snake_steer_ppo
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral                   # the paper's reference gait: alpha 30, omega 120, delta 40
    action_mode: gait
    modulate_frequency: false       # omega fixed: steering only, LOS's authority
    phi0_max_deg: 30.0              # the same saturation as LOS (phi_0,max)
    # LOS's information (p_y, theta_bar) plus the CM velocity and the last command; not the
    # gait phase nor the joint angles, with which PPO learns to swing phi_0 with the gait
    # cycle (faster, at several times the energy).
    observation_fields: [cross_track_error, heading_error, path_velocity, previous_action]
    max_episode_seconds: 60.0       # convergence takes ~20 s, the rest teaches holding the path
    start_offset_range: [0.5, 3.0]  # m, random side: the evaluation's randomized distribution
    start_heading_max_deg: 100.0
    cross_track_weight: 10.0        # 10 x |p_y| per second: holding the path outweighs progress
    out_of_band_weight: 2.0         # 2 per second outside the 0.1 m band: prices convergence time
    on_path_weight: 2.0             # up to 2 per second within ~5 cm of the path
    energy_weight: 0.05             # per J: the approach's turning costs energy
  n_envs: 64                        # one batched simulator: 64 robots cost ~4x less per step than 16
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  ppo:
    n_steps: 128                    # 64 x 128 = 8192 samples per update
    batch_size: 2048
    n_epochs: 10
    learning_rate: 3.0e-4           # 1e-3 with 2048-sample updates drifted into phi_0 chatter
    gamma: 0.99                     # 0.1 s steps: horizon ~10 s
    log_std_init: -1.0              # exploration std 0.37 (11 deg of phi_0): noise costs torque
train:
  total_timesteps: 2000000
  checkpoint_interval: 500000
  eval_interval: 10000000           # no periodic evaluation (the end-of-run one still runs):
  eval_scenarios: [lateral-parallel-1.8]  # evaluate.py --suite randomized is the measure
  device: cpu
