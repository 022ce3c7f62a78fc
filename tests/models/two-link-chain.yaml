# A two-link chain on the seat, without a head: no bodies and no head restraint. A test rig,
# not a neck: it shows that any valid model runs (`whiplash simulate`) and gives its channels
# and their peaks, the criteria that need a head left out. Conventions as every model's: x
# forward, y up, origin at the root pivot; angles from the vertical, positive forward.
description: two uniform rods on the seat, a rear-impact half-sine, no head

gravity: 9.81 m/s^2

links:
  - name: lower
    mass: 1 kg
    length: 20 cm              # a uniform rod: CG at mid-length (the default)
    inertia: 3.3e-3 kg*m^2     # m*l^2/12 about its CG
    angle: 5 deg
  - name: upper
    mass: 0.5 kg
    length: 15 cm
    inertia: 9.4e-4 kg*m^2
    angle: 10 deg

pivots:
  - name: root
    below: seat
    above: lower
    spring: { flexion: 30 N*m/rad, extension: 40 N*m/rad }
    damping: 0.5 N*m*s/rad
  - name: joint
    below: lower
    above: upper
    spring: { flexion: 10 N*m/rad, extension: 15 N*m/rad }
    damping: 0.2 N*m*s/rad

pulse:
  half_sine: { delta_v: 10 km/h, duration: 100 ms }

posture: equilibrium           # a constant preload balances gravity at t = 0

scenario:
  duration: 200 ms
  sample_rate: 1 kHz
