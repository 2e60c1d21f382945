# Current track (issue 11): the steering track's policy (phi_0 only, LOS's authority and
# information plus the CM velocity) with integral LOS's extra information, the integral of p_y
# (cross_track_integral, docs/envs.md#observations), trained in random constant currents of
# 0.03-0.08 m/s, compared with integral LOS (paper gains, and the gains tuned for cross currents
# in baselines/tuned/current/) on held-out random starts in 0.05-0.07 m/s cross currents:
#   .venv/bin/python evaluate.py --run runs/snake_current_ppo/latest --suite randomized-current \
#       --baseline ilos --episodes 20
# Targets (configs/targets/snake_current.yaml): converges in every episode, median convergence
# <= 0.5x paper-gain ILOS and below tuned ILOS, steady mean |p_y| <= 0.02 m.
# STATUS: shown over five seeds; one target met (steady), one not resolved, two missed.
# The config: a mirror-symmetric policy (algo.mirror_symmetric, docs/envs.md#mirror-symmetry), a
# one-off cost for leaving the corridor (corridor_penalty 1000: without it an exit ends 32 per
# second of running costs), 4M steps, and training starts from any heading
# (start_heading_max_deg 180; the suite's starts stay within +-100 deg)
# (docs/learning.md#training-from-every-heading). Each seed (train.py --config
# configs/snake_current_ppo.yaml --set experiment.seed=K; 615 s alone on 2 cores, 2.5 % over
# the 10-min target; 12-13 min with two runs sharing them) on the same 200 held-out episodes
# (evaluate.py --run RUN --suite randomized-current --episodes 20 --no-baseline; python -m
# evaluation.seeds --targets configs/targets/snake_current.yaml --reference <evaluate.py
# --controller ilos --gains baselines/tuned/current/ilos-tuned.json --suite randomized-current
# --episodes 20>), seeds 0-4:
#   converged 1.0, 0.985, 1.0, 1.0, 1.0 (0.997 [0.989, 1.005]): missed (3 of 1,000)
#   median convergence / paper ILOS's 64.6 s: 0.45, 0.54, 0.42, 0.48, 0.51 (0.48 [0.42, 0.54]):
#     not resolved; / tuned ILOS's 22.1 s: 1.41 [1.24, 1.59]: missed
#   steady mean |p_y| 0.0061, 0.022, 0.0087, 0.0058, 0.0083 m (0.0102 [0.0018, 0.0186]): met
#   energy 82-125 J/m (ILOS 74, tuned ILOS 80); no episode leaves the corridor
# pretrained/snake_current_ppo is seed 0. With +-100 deg training starts five seeds converged
# in 0.92 [0.80, 1.04]: episodes left the corridor circling.
experiment:
  name: snake_current_ppo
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
    # ... plus the integral of p_y (integral LOS's information, docs/envs.md#observations):
    # without it the policy settled up to 0.5 m off the path in some currents.
    observation_fields:
      [cross_track_error, heading_error, path_velocity, previous_action, cross_track_integral]
    cross_track_integral_band: 0.3  # m: integral LOS's soft anti-windup (a 0.5 m band winds up)
    max_episode_seconds: 120.0      # the integral acts over tens of seconds: the steady state
    start_offset_range: [0.5, 3.0]  # m, random side: the evaluation's randomized distribution
    start_heading_max_deg: 180.0    # trained from any heading (the suite: +-100 deg); at 100 the
                                    # policies circled out of the corridor once turned past the path
    random_current_max: 0.08        # m/s, uniform direction per episode and magnitude in
    random_current_min: 0.03        # [0.03, 0.08] m/s: the evaluation's strong currents
    cross_track_weight: 10.0        # 10 x |p_y| per second: holding the path outweighs progress
    out_of_band_weight: 2.0         # 2 per second outside the 0.1 m band: prices convergence time
    on_path_weight: 2.0             # up to 2 per second within ~5 cm of the path
    energy_weight: 0.05             # per J: the approach's turning costs energy
    corridor_penalty: 1000.0        # > staying 3 m off, 32/s x 0.1 s / (1 - gamma) = 640
  n_envs: 64                        # one batched simulator: 64 robots cost ~4x less per step than 16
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
    learning_rate: 3.0e-4           # 1e-3 with 2048-sample updates drifted into phi_0 chatter
    gamma: 0.995                    # 0.1 s steps: horizon ~20 s, for the integral's slow effect
    log_std_init: -1.0              # exploration std 0.37 (11 deg of phi_0): noise costs torque
train:
  total_timesteps: 4000000         # 2M: 0.81 of the episodes converge over five seeds
  checkpoint_interval: 500000
  eval_interval: 10000000           # no periodic evaluation (the end-of-run one still runs):
  eval_scenarios: [lateral-parallel-1.8]  # evaluate.py --suite randomized-current is the measure
  device: cpu
