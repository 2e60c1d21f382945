# Search space of the batoid-under-sensing LQR gains study (docs/controllers.md#tuned-gains).
# Defaults (the thesis's design, LQRConfig): v0 0.15 m/s; deviations 0.05 m/s, 0.25 m,
# 0.05 m/s, 0.5 rad, 0.1 rad/s; force 0.1 N; heading command limit 90 deg.
parameters:
  design_speed: {type: float, low: 0.08, high: 0.25}                       # v0 [m/s]
  speed_deviation: {type: float, low: 0.01, high: 0.5, log: true}          # [m/s]
  cross_track_deviation: {type: float, low: 0.05, high: 2.0, log: true}    # [m]
  cross_track_rate_deviation: {type: float, low: 0.01, high: 0.5, log: true}  # [m/s]
  heading_deviation: {type: float, low: 0.05, high: 2.0, log: true}        # [rad]
  yaw_rate_deviation: {type: float, low: 0.02, high: 1.0, log: true}       # [rad/s]
  force_deviation: {type: float, low: 0.02, high: 1.0, log: true}          # [N]
  max_heading_command_deg: {type: float, low: 20.0, high: 90.0}            # [deg]
