# Case A (SPEC §2): 2D dam break over a triangular sill — the CADAM flume test.
# x runs from the upstream (reservoir) wall; the gate at x = 15.5 m is removed at t = 0.
# Measured depths: mpsframe/data/cadam_triangular_sill/ (digitized; cite the CADAM
# project, Hiver 2000, as described in that folder's README).
# Paper resolution: l0 = 0.02 m, dt = 0.002 s.  Coarser: --set numerics.l0=0.05
parameters:
  x_gate: 15.5        # m, gate position (reservoir length)
  h_reservoir: 0.75   # m
  x_toe: 25.5         # m, upstream toe of the sill (10 m downstream of the gate)
  sill_height: 0.4    # m, apex 13 m downstream of the gate
  sill_half_length: 3.0
  h_pool: 0.15        # m, pool between the sill and the end wall
  length: 38.0        # m, channel length
scene:
  name: cadam2d
  dimension: 2
  # open at the top: a splash drop thrown over the 2 m high flume is lost, not a failure
  # (at l0 = 0.02 m one left at t = 12.15 s, where the overflow plunges into the pool)
  domain: {min: [0.0, 0.0], max: [=length, 2.0], remove_outside: true}
  # fill: volume — at l0 = 0.02 m 0.75 m and 0.15 m are 37.5 and 7.5 layers; whole layers
  # would hold 0.74 m and 0.14 m, so the top layer is filled at every other site
  fluid:
    - {min: [0.0, 0.0], max: [=x_gate, =h_reservoir], fill: volume}
    - {min: [=x_toe + sill_half_length, 0.0], max: [=length, =h_pool], fill: volume}
  solids:
    - {type: tank, min: [0.0, 0.0], max: [=length, 2.0]}
    - type: bed_profile
      points: [[=x_toe, 0.0], [=x_toe + sill_half_length, =sill_height], [=x_toe + 2 * sill_half_length, 0.0]]
  gauges:
    - {name: P1, position: [=x_gate + 4], reference: "cadam_triangular_sill:G4", bed: 0.0}
    - {name: P2, position: [=x_gate + 10], reference: "cadam_triangular_sill:G10", bed: 0.0}
    - {name: P3, position: [=x_gate + 13], reference: "cadam_triangular_sill:G13", bed: =sill_height}
    - {name: P4, position: [=x_gate + 20], reference: "cadam_triangular_sill:G20", bed: 0.0}
  # the discharge (m^2/s per unit width, downstream positive) through the gate and over the
  # sill's apex: discharge.csv every run.gauge_interval, hydrographs in `mpsframe report`
  sections:
    - {name: gate, position: [=x_gate]}
    - {name: sill_apex, position: [=x_toe + sill_half_length]}
physics: {rho: 1000.0, nu: 1.01e-6, gravity: [0.0, -9.8]}
numerics:
  l0: 0.02
  dt: 0.002
  courant: 0.3        # dt is cut below 0.002 s only when max|v| dt / l0 would exceed 0.3
  # mpsframe's stable set (README "Validation"): the paper's stages (eq. 4 gradient, plain
  # eq. 6 Laplacian at 4 l0) let particle noise grow in water at rest
  re_laplacian: 2.1
  laplacian: corrected
  stages:
    gradient: {type: corrected, reference: min_dynamic}
    # BiCGSTAB (the corrected Laplacian is not symmetric) preconditioned by a cell-aggregation
    # multigrid V-cycle: 12 iterations per solve instead of Jacobi's 220 at l0 = 0.02 m, the
    # solve 2.9x and the step 1.8x faster (docs/performance.md); {type: pbicgstab} is Jacobi's
    solver: {type: pbicgstab_multigrid}
    # bed resistance over the water column, n of the data's source model (README
    # "Validation": without it the surge reaches P2 and P3 1.1 and 1.5 s early)
    friction: {type: manning, n: 0.0125}
    # inelastic collision of neighbours closer than l0 (the stable set; with 0.5 l0 a
    # spray particle was shot out of the 2 m high flume at t = 11.8 s), between fluid
    # particles only: the sill's wall particles are a lattice staircase whose step
    # corners, hit inelastically, held back the overflow (README "Validation": P4 +1.49 s
    # late at l0 = 0.05 m with wall collisions, +0.11 s without)
    collision: {type: pairwise, distance: 1.0, walls: false}
run:
  end_time: 40.0
  gauge_interval: 0.02
outputs:
  - {type: snapshots_npz, every_s: 1.0}
report:
  arrival_tolerance_s: 0.2  # the paper-resolution target (0.3 s at l0 = 0.05 m, tests/cases/test_cadam_coarse.py)
  profile_times: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0]
  # the arrivals scored again at 0.03 and 0.05 m: P1 and P2 are as early there as at
  # 0.01 m (bore fronts, not a thin tip; docs/validation/tanks_and_collapses.md "Case A's early arrivals")
  arrival_thresholds_m: [0.03, 0.05]
