# a damping factor whose rotations repeat
links:
  - name: torso
    mass: 8 kg
    length: 10 cm
    inertia: 6.78e-3 kg*m^2
    angle: 20 deg
  - name: neck
    mass: 0 kg
    length: 5 cm
    inertia: 0 kg*m^2
    angle: 30 deg
pivots:
  - name: t1
    below: seat
    above: torso
    spring: { flexion: 100 N*m/rad, extension: 140 N*m/rad }
    damping: 2.5 N*m*s/rad
  - name: oc
    below: torso
    above: neck
    spring: { flexion: 20 N*m/rad, extension: 50 N*m/rad }
    damping: 2 N*m*s/rad
    damping_factor: [[-20 deg, 2], [0 deg, 1], [0 deg, 1], [20 deg, 2]]
bodies:
  - name: head
    link: neck
    mass: 5.5 kg
    inertia: 0.035 kg*m^2
head_restraint:
  body: head
  head_radius: 10 cm
  backset: 8 cm
  stiffness: 20000 N/m
  damping: 5000 N*s/m^2
pulse:
  half_sine: { delta_v: 20 km/h, duration: 100 ms }
