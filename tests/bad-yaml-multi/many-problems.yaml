# Many independent problems in one file: every one is reported at once, in source order.
gravity: 9.81 m/s                # a speed, not an acceleration
links:
  - name: torso
    mass: -8 kg                  # negative mass
    length: 10 cm
    cg: 12 cm                    # beyond the link's end
    inertia: 6.78e-3 kg*m^2
    angle: 20 deg
  - name: neck
    mass: 0 kg
    length: 5 furlong            # unknown unit
    inertia: 0 kg*m^2
    angle: 30 deg
pivots:
  - name: t1
    below: seat
    above: torso
    spring: { flexion: 100 N*m/rad, extension: 140 N*m/rad }
    damping: -2.5 N*m*s/rad      # negative damping
  - name: oc
    below: torso
    above: nek                   # no such link
    spring: { flexion: 40 N*m/rad, extension: 80 N*m/rad }
bodies:
  - name: head
    link: neck
    mass: 5.5 kg
    inertia: .nan                # not a finite number
head_restraint:
  body: face                     # no such body
  head_radius: 10 cm
  backset: -1 cm                 # the head would start inside the restraint
  stiffness: 20000 N/m
  damping: 5000 N*s/m^2
pulse:
  half_sine: { delta_v: 20 km/h, duration: 0 ms }   # zero duration
scenario:
  awareness: 0                   # must be positive
