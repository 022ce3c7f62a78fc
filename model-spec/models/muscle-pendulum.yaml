# The muscle-pendulum: one rod on the seat, a spring-damper at its pivot and one extensor muscle
# (OpenSim 4.6's DeGrooteFregly2016Muscle, rigid tendon) from the seat behind the pivot to the rod.
# Small enough to check by hand and against OpenSim; the suite checks it against an independent
# evaluation (tests/tests/muscle_pendulum.rs). Conventions as every model's: x forward, y up,
# origin at the root pivot; angles from the vertical, positive forward.
description: one rod on the seat pulled back by one DeGrooteFregly2016 extensor, excited from 20 ms

gravity: 9.81 m/s^2

links:
  - name: rod
    mass: 4 kg
    length: 20 cm
    cg: 10 cm                  # from its lower end
    inertia: 0.02 kg*m^2       # about its CG
    angle: 0 deg               # upright, at rest

pivots:
  - name: base
    below: seat                # the seat does not move: the pulse below is zero
    above: rod
    spring: { flexion: 20 N*m/rad, extension: 20 N*m/rad }   # relaxed at the initial angle
    damping: 0.1 N*m*s/rad

muscles:
  - name: extensor
    origin: { on: seat, x: -5 cm, y: 0 cm }        # 5 cm behind the pivot, at its height
    insertion: { on: rod, along: 15 cm, normal: 0 cm }  # 15 cm up the rod from the pivot
    max_isometric_force: 200 N
    optimal_fiber_length: 12 cm
    tendon_slack_length: 5 cm
    pennation_angle_at_optimal: 0 deg
    max_contraction_velocity: 10                   # optimal fibre lengths per second
    fiber_damping: 0
    default_activation: 0.01
    # passive_fiber_strain_at_one_norm_force, active_force_width_scale and the activation
    # dynamics (15 ms, 60 ms, smoothing 0.1) at OpenSim's defaults
    excitation:
      table: [[20 ms, 0.01], [30 ms, 1]]   # held at 0.01 before 20 ms and at 1 after 30 ms

pulse:                         # no pulse: a half-sine of zero velocity change
  half_sine: { delta_v: 0 m/s, duration: 100 ms }

posture: none                  # no preload: the posture is as given

scenario:
  duration: 300 ms
  sample_rate: 10 kHz
