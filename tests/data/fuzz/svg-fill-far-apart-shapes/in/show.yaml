show: s
drones: 6
timestep: 0.1
formations:
  - name: a
    at: 10.0
    size: 10
    shape: {svg: d.svg, mode: fill}
    center: [0, 0, 10]
land: 20.0
