# Search space of the current-track integral LOS gains study (docs/controllers.md#tuned-gains).
parameters:
  look_ahead_distance: {type: float, low: 0.15, high: 2.0}   # Delta [m]
  heading_gain: {type: float, low: 0.1, high: 2.0}           # k_theta
  max_joint_offset_deg: {type: float, low: 10, high: 30}     # phi_0,max <= phi0_max_deg (30)
  integral_gain: {type: float, low: 0.01, high: 1.0, log: true}  # sigma
