# Hydrostatic 2D tank: 1 m of water at rest in a 0.5 m wide tank.  After settling the
# pressure near the bottom should be rho g H and the particles should stay at rest.
scene:
  name: tank2d
  dimension: 2
  domain: {min: [0.0, 0.0], max: [0.5, 1.5]}
  fluid:
    - {min: [0.0, 0.0], max: [0.5, 1.0]}
  solids:
    - {type: tank, min: [0.0, 0.0], max: [0.5, 1.5]}
  gauges:
    - {name: centre, position: [0.25]}
numerics:
  l0: 0.025
  dt: 0.002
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
  end_time: 5.0
  gauge_interval: 0.05
