# A flood hydrograph routed along a dry channel (2D): water enters at x = 0 through an
# inflow face (scene.inflows) as a triangular hydrograph, 0 -> 0.08 m^2/s at 2 s -> 0 at
# 8 s (0.32 m^2 per unit width in all), at its critical depth (entry: critical), and runs 12 m over a bed with Manning's
# n = 0.0125 (the CADAM flume's) to an open end.  Three sections and gauges record the
# wave as it flattens and slows; `mpsframe report RUN_DIR` draws them beside the
# shallow-water (de Saint-Venant) model of the same channel, friction and inflow, which
# is what flood routing is usually done with.  tests/physics/test_flood_routing.py runs
# it; docs/validation/inflows.md has the comparison.
parameters:
  length: 12.0        # m, the channel's open end
  face_depth: 0.15    # m, the inflow face; water enters through its lowest rows, h_c = (q^2/g)^(1/3) deep (0.087 m at the peak)
scene:
  name: flood2d
  dimension: 2
  domain: {min: [-0.1, 0.0], max: [=length, 0.6], remove_outside: true}
  solids:
    - {type: box, min: [-1.0, -1.0], max: [=length + 1, 0.0]}  # the bed, under the inflow's buffer too
  inflows:
    - {name: flood, direction: +x, at: 0.0, min: [0.0], max: [=face_depth],
       entry: critical, discharge: [[0.0, 0.0], [2.0, 0.08], [8.0, 0.0]]}
  gauges:
    - {name: x2, position: [2.0], bed: 0.0}
    - {name: x6, position: [6.0], bed: 0.0}
    - {name: x10, position: [10.0], bed: 0.0}
  sections:
    - {name: x2, position: [2.0]}
    - {name: x6, position: [6.0]}
    - {name: x10, position: [10.0]}
physics: {rho: 1000.0, nu: 1.01e-6, gravity: [0.0, -9.8]}
numerics:
  l0: 0.01            # the peak's 0.05-0.09 m is 5-9 layers
  dt: 0.002
  courant: 0.3
  # the 2D stable set of cadam2d, with its bed friction
  re_laplacian: 2.1
  laplacian: corrected
  stages:
    gradient: {type: corrected, reference: min_dynamic}
    solver: {type: pbicgstab}
    friction: {type: manning, n: 0.0125}
    collision: {type: pairwise, distance: 1.0, walls: false}
run: {end_time: 16.0, gauge_interval: 0.02}
outputs:
  - {type: gauges_csv}
  - {type: snapshots_npz, every_s: 2.0}
report:
  shallow_water: {cell_m: 0.02}
  profile_times: [2, 4, 6, 8, 10]
