show: x
drones: 4
timestep: 0.1
formations:
  - name: a
    at: 10.0
    shape: {box: {width: 25, height: 1.0e-9, depth: 1.0e-9}, fill: volume}
    center: [0, 0, 10]
land: 20.0
