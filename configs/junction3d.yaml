# Two inflows meeting at a right-angled channel junction (3D): a main channel 0.3 m wide
# along x takes a side channel 0.2 m wide from the south at x = 1.0-1.2 m; each is fed
# 0.01 m^3/s through an inflow face 0.2 m deep (scene.inflows), entering at its critical
# depth (entry: critical: the face's lowest 3 and 4 rows, not water falling from 0.2 m
# into the dry channels; later the rows of the pool that backs up to the faces), and the
# joined flow leaves through the open end at x = 3 m.  Sections measure what each branch
# brings and what leaves; `mpsframe report RUN_DIR` draws them beside the prescribed inflows and the
# shallow-water model of the same plan (report.shallow_water).  No measurements: a
# check of volume (the outlet carries the sum once the junction's pool stands) and of
# the 3D inflows against the depth-averaged model (docs/validation/inflows.md).
parameters:
  width: 0.3          # m, main channel
  side_width: 0.2     # m, side channel
  x_join: 1.0         # m, where the side channel opens (its upstream wall)
  side_length: 0.8    # m, side channel length south of the main channel
  length: 3.0         # m, the main channel's open end
  face_depth: 0.2     # m, both inflow faces
  q: 0.01             # m^3/s, each inflow
scene:
  name: junction3d
  dimension: 3
  domain: {min: [-0.1, =-side_length - 0.1, 0.0], max: [=length, =width, 0.6], remove_outside: true}
  solids:
    - {type: box, min: [-1.0, -2.0, -1.0], max: [=length + 1, =width + 1, 0.0]}             # the bed
    - {type: box, min: [-1.0, =width, -1.0], max: [=length + 1, =width + 1, 1.0]}           # north wall
    - {type: box, min: [-1.0, -2.0, -1.0], max: [=x_join, 0.0, 1.0]}                        # south wall, upstream
    - {type: box, min: [=x_join + side_width, -2.0, -1.0], max: [=length + 1, 0.0, 1.0]}    # south wall, downstream
  inflows:
    - {name: main, direction: +x, at: 0.0, min: [0.0, 0.0], max: [=width, =face_depth], discharge: =q,
       entry: critical}
    - {name: side, direction: +y, at: =-side_length, min: [=x_join, 0.0], max: [=x_join + side_width, =face_depth],
       discharge: =q, entry: critical}
  gauges:
    - {name: main, position: [0.6, =0.5 * width], bed: 0.0}
    - {name: side, position: [=x_join + 0.5 * side_width, -0.4], bed: 0.0}
    - {name: below, position: [2.0, =0.5 * width], bed: 0.0}
  sections:
    - {name: main, start: [0.6, 0.0], end: [0.6, =width]}
    - {name: side, start: [=x_join + side_width, -0.4], end: [=x_join, -0.4]}   # positive along +y
    - {name: below, start: [2.0, 0.0], end: [2.0, =width]}
physics: {rho: 1000.0, nu: 1.01e-6, gravity: [0.0, 0.0, -9.8]}
numerics:
  l0: 0.02
  dt: 0.004
  courant: 0.3
  # the 3D stable set (building3d, bend90)
  re_laplacian: 2.1
  laplacian: corrected_limited
  stages:
    gradient: {type: corrected, reference: min_dynamic}
    solver: {type: pbicgstab}
    collision: {type: pairwise, distance: 1.0, walls: false}
run: {end_time: 10.0, gauge_interval: 0.02}  # the pool stands from about 14 s: --end-time 20
outputs:
  - {type: gauges_csv}
  - {type: snapshots_npz, every_s: 2.0}
report:
  shallow_water: {cell_m: 0.02}
