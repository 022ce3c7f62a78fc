# A three-link neck with one pivot of each joint law, for the tests of the laws through the
# equations (the Jacobian, the tangents, the energy) and the generated code:
# - `base`, bilinear;
# - `lower`, a smooth table (a neutral zone stiffening towards both ends) with a damping
#   factor that rises towards the ends of its range (no two factors alike: beside a flat
#   secant the cubic's slopes switch between 0 and a mean as a point moves, a kink in the
#   points that a difference quotient of the sensitivities would straddle);
# - `oc`, a range of motion: bilinear, stiffening exponentially past a limit each way.
description: one pivot of each joint law, for the tests
links:
  - { name: torso, mass: 8 kg, length: 10 cm, inertia: 6.78e-3 kg*m^2, angle: 20 deg }
  - { name: neck, mass: 1 kg, length: 8 cm, inertia: 1e-3 kg*m^2, angle: 25 deg }
  - { name: skull, mass: 0 kg, length: 5 cm, inertia: 0 kg*m^2, angle: 30 deg }
pivots:
  - name: base
    below: seat
    above: torso
    spring: { flexion: 100 N*m/rad, extension: 140 N*m/rad }
    damping: 2.5 N*m*s/rad
  - name: lower
    below: torso
    above: neck
    spring:
      smooth_table:
        - [-40 deg, -30 N*m]
        - [-15 deg, -1 N*m]
        - [0 deg, 0 N*m]
        - [10 deg, 0.5 N*m]
        - [35 deg, 20 N*m]
    damping: 0.8 N*m*s/rad
    damping_factor: [[-40 deg, 4], [0 deg, 1], [20 deg, 1.2], [35 deg, 3]]
  - name: oc
    below: neck
    above: skull
    spring:
      flexion: 20 N*m/rad
      extension: 30 N*m/rad
      range_of_motion:
        flexion: { limit: 15 deg, moment: 0.5 N*m, scale: 8 deg }
        extension: { limit: 20 deg, moment: 0.8 N*m, scale: 6 deg }
    damping: 0.5 N*m*s/rad
bodies:
  - { name: head, link: skull, mass: 4.5 kg, inertia: 0.02 kg*m^2 }
pulse:
  half_sine: { delta_v: 20 km/h, duration: 100 ms }
