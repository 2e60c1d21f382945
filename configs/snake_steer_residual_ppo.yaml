# Steering track (issue 11), residual form: PPO learns a correction to tuned LOS's phi_0,
#   phi_0 command = clip(LOS_tuned(observation) + 0.5 * agent(observation), -1, 1)  (agents/residual.py)
# on the paper's lateral undulation (alpha 30 deg, omega 120 deg/s, delta 40 deg): the agent sets
# only phi_0 within +-30 deg, LOS's authority, and starts from LOS with the gains tuned for the
# convergence time on this training distribution (baselines/tuned/steering/los-tuned.json).
# The reward prices the convergence time itself (out_of_band 5 per second outside the 0.1 m band)
# and pays little for progress along the path (1 per metre, not snake_steer_ppo.yaml's 10): at
# 10 per metre, a steep approach forgoes more progress than converging sooner earns, and the
# residual drifted to a slower, flatter approach than its base (docs/learning.md#a-residual-on-tuned-los).
# Compared with paper-gain and tuned LOS on held-out random starts:
#   .venv/bin/python evaluate.py --run runs/snake_steer_residual_ppo/latest --suite randomized --episodes 20
# Five seeds and the claim over them (docs/results_seeds.md), as for snake_steer_ppo.yaml:
#   train.py --config configs/snake_steer_residual_ppo.yaml --set experiment.seed=K   (K = 0..4)
#   evaluate.py --run <seed K's run> --suite randomized --episodes 20 --no-baseline --out EVAL_K
#   python -m evaluation.seeds --targets configs/targets/snake_steer.yaml --reference REF EVAL_*
#     (REF: evaluate.py --controller los --gains baselines/tuned/steering/los-tuned.json
#      --suite randomized --episodes 20 --out REF)
# RESULT (docs/results_seeds.md#the-residual-on-tuned-los; 5 seeds x the same 200 held-out
# episodes; mean over seeds [95 % t interval]): converged 1000/1000 (met); median convergence
# 0.70x paper LOS [0.66, 0.74] (target <= 0.75x: met) and 0.92x tuned LOS [0.87, 0.98]
# (target < 1: met); steady mean |p_y| 0.011 m [0.008, 0.015] (<= 0.02: met); energy per
# metre 1.00x LOS [0.97, 1.04] (<= 1.05x: met). The trade: along the path it swims at 0.09-0.11
# m/s in the steady state, against tuned LOS's 0.125 (at 35-38 J/m against 48). Seed 0 is
# pretrained/snake_steer_residual_ppo (0.68x LOS, 0.89x tuned LOS, 0.0085 m, 0.97x the energy).
# Cost: 2M steps in 174 s on an idle 2-core machine (seed 0, 11.5k steps/s; the run reproduces
# the shipped seed 0's weights bit for bit); 754-833 s per seed with 5-7 jobs sharing the cores.
experiment:
  name: snake_steer_residual_ppo
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral                   # the paper's reference gait: alpha 30, omega 120, delta 40
    action_mode: gait
    modulate_frequency: false       # omega fixed: steering only, LOS's authority
    phi0_max_deg: 30.0              # the same saturation as LOS (phi_0,max)
    # LOS's information (p_y, theta_bar) plus the CM velocity and the last command (as
    # snake_steer_ppo.yaml; the base LOS reads p_y and theta_bar from the same observation).
    observation_fields: [cross_track_error, heading_error, path_velocity, previous_action]
    max_episode_seconds: 60.0       # convergence takes ~15 s, the rest teaches holding the path
    start_offset_range: [0.5, 3.0]  # m, random side: the evaluation's randomized distribution
    start_heading_max_deg: 100.0
    progress_weight: 1.0            # per metre along the path: enough to keep swimming along it
    cross_track_weight: 1.0         # |p_y| per second: the approach is priced by out_of_band
    out_of_band_weight: 5.0         # 5 per second outside the 0.1 m band: the convergence time
    on_path_weight: 2.0             # up to 2 per second within ~5 cm of the path: the steady error
    energy_weight: 0.07             # per J: at 0.05 the faster entry cost 1.08x LOS's energy
  residual: los                     # the agent corrects LOS's phi_0 ...
  residual_gains: baselines/tuned/steering/los-tuned.json  # ... with the tuned gains
  residual_scale: 0.5               # a correction of up to half the action range (15 deg)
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
    learning_rate: 3.0e-4
    gamma: 0.99                     # 0.1 s steps: horizon ~10 s (0.995 converged later)
    log_std_init: -1.0              # exploration std 0.37, x 0.5: 5.5 deg of phi_0
train:
  total_timesteps: 2000000
  checkpoint_interval: 500000
  eval_interval: 10000000           # no periodic evaluation (the end-of-run one still runs):
  eval_scenarios: [lateral-parallel-1.8]  # evaluate.py --suite randomized is the measure
  device: cpu
