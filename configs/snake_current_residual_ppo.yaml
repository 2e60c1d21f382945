# Current track (issue 11), residual form: PPO learns a correction to tuned integral LOS's phi_0,
#   phi_0 command = clip(ILOS_tuned(observation) + 0.5 * agent(observation), -1, 1)
# (agents/residual.py), in random constant currents of 0.03-0.08 m/s, on the paper's lateral
# undulation: the agent sets only phi_0 within +-30 deg, ILOS's authority, and starts from
# integral LOS with the gains tuned for cross currents (baselines/tuned/current/ilos-tuned.json).
# Integral LOS is stateful: each robot's integral restarts with its episode (LOSPolicy.reset_rows).
# The reward is the steering residual's (configs/snake_steer_residual_ppo.yaml): progress 1 per
# metre, cross-track 1, 5 per second outside the 0.1 m band, and gamma 0.99; with
# snake_current_ppo.yaml's reward the residual ended at 1.7x its base's convergence time
# (docs/learning.md, the current track).
# Compared with paper-gain and tuned ILOS on held-out random starts in 0.05-0.07 m/s cross currents:
#   .venv/bin/python evaluate.py --run runs/snake_current_residual_ppo/latest \
#       --suite randomized-current --baseline ilos --episodes 20
# Five seeds and the claim over them (docs/results_seeds.md#the-residual-on-tuned-ilos):
#   train.py --config configs/snake_current_residual_ppo.yaml --set experiment.seed=K   (K = 0..4)
#   evaluate.py --run <seed K's run> --suite randomized-current --episodes 20 --no-baseline \
#       --out EVAL_K
#   python -m evaluation.seeds --targets configs/targets/snake_current.yaml --reference REF EVAL_*
#     (REF: evaluate.py --controller ilos --gains baselines/tuned/current/ilos-tuned.json
#      --suite randomized-current --episodes 20 --out REF)
# RESULT (docs/results_seeds.md#the-residual-on-tuned-ilos; 5 seeds x the same 200 held-out
# episodes; mean over seeds [95 % t interval]): converged 1000/1000 (met); median convergence
# 0.36x paper ILOS [0.35, 0.38] (target <= 0.5x: met) and 1.065x tuned ILOS [1.01, 1.12]
# (target < 1: missed; seed 0 1.005x, the others 1.05-1.12x); steady mean |p_y| 0.0076 m
# [0.0067, 0.0085] (<= 0.02: met). The trade runs the other way from the steering residual's:
# it holds the path 2.2x closer than tuned ILOS (0.0165 m) on 0.89x its energy per metre (71
# against 80 J/m) and swims along the path at 0.100 m/s (tuned ILOS 0.087), but does not
# converge sooner. Seed 0 is pretrained/snake_current_residual_ppo (0.34x paper ILOS, 1.005x
# tuned ILOS, 0.0071 m, 72 J/m).
# Cost: 2M steps in 267 s on an idle 2-core machine (seed 0, 7.7k steps/s; bit for bit the
# weights of the same seed trained beside other jobs); 331-614 s per seed with 2-4 jobs sharing.
experiment:
  name: snake_current_residual_ppo
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral                   # the paper's reference gait: alpha 30, omega 120, delta 40
    action_mode: gait
    modulate_frequency: false       # omega fixed: steering only, ILOS's authority
    phi0_max_deg: 30.0              # the same saturation as ILOS (phi_0,max)
    # ILOS's information (p_y, theta_bar, the integral of p_y) plus the CM velocity and the last
    # command, as snake_current_ppo.yaml (the base reads p_y and theta_bar from the same
    # observation and keeps its own integral; without the env's: 31.4 s, not 24.6, on 30 starts).
    observation_fields:
      [cross_track_error, heading_error, path_velocity, previous_action, cross_track_integral]
    cross_track_integral_band: 0.3  # m: integral LOS's soft anti-windup (a 0.5 m band winds up)
    max_episode_seconds: 120.0      # the integral acts over tens of seconds: the steady state
    start_offset_range: [0.5, 3.0]  # m, random side: the evaluation's randomized distribution
    start_heading_max_deg: 180.0    # trained from any heading (the suite: +-100 deg)
    random_current_max: 0.08        # m/s, uniform direction per episode and magnitude in
    random_current_min: 0.03        # [0.03, 0.08] m/s: the evaluation's strong currents
    progress_weight: 1.0            # per metre along the path: enough to keep swimming along it
    cross_track_weight: 1.0         # |p_y| per second: the approach is priced by out_of_band
    out_of_band_weight: 5.0         # 5 per second outside the 0.1 m band: the convergence time
    on_path_weight: 2.0             # up to 2 per second within ~5 cm of the path: the steady error
    energy_weight: 0.05             # per J (0.02: one of 30 screening starts never converged)
    corridor_penalty: 1000.0        # a one-off cost for leaving the corridor, as snake_current_ppo
  residual: ilos                    # the agent corrects integral LOS's phi_0 ...
  residual_gains: baselines/tuned/current/ilos-tuned.json  # ... with the tuned gains
  residual_scale: 0.5               # a correction of up to half the action range (15 deg)
  n_envs: 64                        # one batched simulator: 64 robots cost ~4x less than 16
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  mirror_symmetric: true            # the task's reflection about the path built in
  ppo:
    n_steps: 128                    # 64 x 128 = 8192 samples per update
    batch_size: 2048
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.99                     # horizon ~10 s (0.995: 1.08x its base, 0.99: 1.04x)
    log_std_init: -1.0              # exploration std 0.37, x 0.5: 5.5 deg of phi_0
train:
  total_timesteps: 2000000          # 4M ended slower than 2M on 30 screening starts
  checkpoint_interval: 500000
  eval_interval: 10000000           # no periodic evaluation (the end-of-run one still runs):
  eval_scenarios: [lateral-parallel-1.8]  # evaluate.py --suite randomized-current is the measure
  device: cpu
