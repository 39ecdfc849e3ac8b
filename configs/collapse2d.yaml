# Collapse of a water column, Martin & Moyce (1952), n^2 = 2: a column of width a and
# height 2a against the left wall of a long tank, released at t = 0.
# Surge front Z = x/a against T = t sqrt(2 g / a); compare with
# mpsframe/data/martin_moyce_1952/ (tests/physics/test_collapse.py).
# a = 0.1 m here (the experiment used 2.25 in); the front in M&M variables does not
# depend on a when viscosity and surface tension are negligible.
scene:
  name: collapse2d
  dimension: 2
  domain: {min: [0.0, 0.0], max: [0.6, 0.4]}
  fluid:
    - {min: [0.0, 0.0], max: [0.1, 0.2]}
  solids:
    - {type: tank, min: [0.0, 0.0], max: [0.6, 0.4]}
  gauges:
    - {name: back_wall, position: [0.01]}
    - {name: x2a, position: [0.2]}
physics: {rho: 1000.0, nu: 1.01e-6}
numerics:
  l0: 0.005
  dt: 0.001
  courant: 0.2
  # mpsframe's stable set (README "Validation"): the paper's stages (eq. 4 gradient, plain
  # eq. 6 Laplacian at 4 l0) let particle noise grow in water at rest
  re_laplacian: 2.1
  laplacian: corrected
  stages:
    gradient: {type: corrected, reference: min_dynamic}
    solver: {type: pbicgstab}  # Jacobi-BiCGSTAB compiled by numba (a PPE this small on one thread; the corrected Laplacian is not symmetric)
    # inelastic collision of neighbours approaching closer than the lattice spacing:
    # damps the slow mode that otherwise grows in water at rest (README "Validation")
    collision: {type: pairwise, distance: 1.0}
run:
  end_time: 0.25
  gauge_interval: 0.005
outputs:
  - {type: snapshots_npz, every_s: 0.01}
report:
  profile_times: [0.05, 0.1, 0.15, 0.2]
  # mpsframe report draws the front against the measured one and scores it up to T = 3
  # (the issue's 10 % target; README "Validation"), and the residual height of the
  # column at the back wall against Martin & Moyce's Table 6 over the whole record
  front:
    reference: "martin_moyce_1952:front_a2.25in_table"
    T_max: 3.0
    height_reference: "martin_moyce_1952:height_a2.25in_table"
    # and the front of the surge's body, the water at least 0.05 / 0.1 / 0.2 a deep: the
    # lead over Martin & Moyce is the thin tip (docs/validation/tanks_and_collapses.md "The column's own fall")
    body_depths_a: [0.05, 0.1, 0.2]
