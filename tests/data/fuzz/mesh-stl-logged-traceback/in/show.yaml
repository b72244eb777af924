show: mesh
drones: 9
timestep: 0.1
formations:
  - name: m
    at: 10.0
    size: 10
    shape: {mesh: m.stl, fill: surface}
    center: [0, 0, 20]
land: 22.0
