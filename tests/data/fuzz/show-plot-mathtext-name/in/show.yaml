show: x
drones: 4
timestep: 0.1
formations:
  - name: '$\frac{1}$'
    at: 10.0
    shape: {circle: {radius: 5}}
    center: [0, 0, 10]
land: 20.0
