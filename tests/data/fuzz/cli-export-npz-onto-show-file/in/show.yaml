show: mini
drones: 4
timestep: 0.1
export_rate: 5.0
home: {spacing: 3.0}
formations:
  - name: ring
    at: 8.0
    hold: 1.0
    shape: {circle: {radius: 5}}
    center: [0, 0, 10]
    color: "#ff2000"
  - name: logo
    at: 16.0
    shape: {svg: logo.svg}
    size: 12
    center: [0, 0, 12]
land: 26.0
