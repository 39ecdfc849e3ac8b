# Dam break against a wall with a pressure sensor: Zhou, De Kat & Buchner (1999), Buchner
# (2002), MARIN.  A column 1.2 m wide and 0.6 m high stands against the left wall of a tank
# 3.22 m long and is released at t = 0 onto the dry floor; the surge hits the right wall,
# runs up it and falls back.  The probe P1 stands on the right wall's face at 0.16 m, the
# centre of the experiment's sensor; its measured pressure is mpsframe/data/buchner_2002/
# (digitized), compared by `mpsframe report` (README "Validation", "Wall pressure").
# l0 = 0.01 m = H/60: the column's width and height and the tank's length are whole
# lattice spacings, so the wall faces stand where the experiment's did.
scene:
  name: buchner2d
  dimension: 2
  domain: {min: [0.0, 0.0], max: [3.22, 1.8], remove_outside: true}  # the run-up along the right wall can pass its top
  fluid:
    - {min: [0.0, 0.0], max: [1.2, 0.6]}
  solids:
    - {type: tank, min: [0.0, 0.0], max: [3.22, 1.8]}
  gauges:  # Zhou et al.'s water-height positions (no measured heights are held here)
    - {name: H1, position: [2.725]}
    - {name: H2, position: [2.228]}
  probes:
    - {name: P1, position: [3.22, 0.16], reference: "buchner_2002:P1"}
physics: {rho: 1000.0, nu: 1.01e-6, gravity: [0.0, -9.81]}
numerics:
  l0: 0.01
  dt: 0.001
  courant: 0.2
  # mpsframe's stable set (README "Validation"), as in collapse2d.yaml
  re_laplacian: 2.1
  laplacian: corrected
  stages:
    gradient: {type: corrected, reference: min_dynamic}
    solver: {type: pbicgstab}  # the corrected Laplacian is not symmetric
    collision: {type: pairwise, distance: 1.0}
run:
  # the measured record ends at t sqrt(g/H) = 7.3, t = 1.81 s
  end_time: 1.85
  gauge_interval: 0.0025  # the probe is sampled at 400 Hz
outputs:
  - {type: snapshots_npz, every_s: 0.05}
report:
  profile_times: [0.4, 0.6, 0.75, 1.0, 1.4, 1.8]
