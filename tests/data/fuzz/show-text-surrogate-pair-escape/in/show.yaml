show: x
drones: 4
timestep: 0.1
formations:
  - name: a
    at: 10.0
    shape: {text: "\ud83d\ude00"}
    center: [0, 0, 10]
land: 20.0
