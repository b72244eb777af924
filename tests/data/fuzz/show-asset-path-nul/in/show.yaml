show: x
drones: 4
timestep: 0.1
formations:
  - name: a
    at: 10.0
    shape: {svg: "a\0b"}
    size: 10
    center: [0, 0, 10]
land: 20.0
