show: far
drones: 1
timestep: 0.1
formations:
  - name: f0
    at: 1.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f1
    at: 3.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f2
    at: 5.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f3
    at: 7.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f4
    at: 9.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f5
    at: 11.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f6
    at: 13.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f7
    at: 15.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
land: 18.0
