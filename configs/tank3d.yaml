# Hydrostatic 3D tank: 1 m of water at rest in a 0.4 m x 0.4 m tank, at l0 = 0.05 m.
# The 3D counterpart of tank2d.yaml and the check of mpsframe's 3D stable set: after
# settling the pressure near the bottom should be rho g H and the particles should stay
# at rest (tests/physics/test_hydrostatic_3d.py).
scene:
  name: tank3d
  dimension: 3
  domain: {min: [0.0, 0.0, 0.0], max: [0.4, 0.4, 1.5]}
  fluid:
    - {min: [0.0, 0.0, 0.0], max: [0.4, 0.4, 1.0]}
  solids:
    - {type: tank, min: [0.0, 0.0, 0.0], max: [0.4, 0.4, 1.5]}
  gauges:
    - {name: centre, position: [0.2, 0.2]}
physics: {rho: 1000.0, nu: 1.01e-6, gravity: [0.0, 0.0, -9.8]}
numerics:
  l0: 0.05
  dt: 0.005
  courant: 0.3
  # mpsframe's 3D stable set (README "Validation"), as in building3d.yaml
  re_laplacian: 2.1
  laplacian: corrected_limited
  stages:
    gradient: {type: corrected, reference: min_dynamic}
    solver: {type: pbicgstab}
    collision: {type: pairwise, distance: 1.0}
run:
  end_time: 5.0
  gauge_interval: 0.05
