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
  - name: f8
    at: 17.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f9
    at: 19.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f10
    at: 21.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f11
    at: 23.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f12
    at: 25.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f13
    at: 27.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f14
    at: 29.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f15
    at: 31.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f16
    at: 33.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f17
    at: 35.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f18
    at: 37.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f19
    at: 39.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f20
    at: 41.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f21
    at: 43.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f22
    at: 45.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f23
    at: 47.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f24
    at: 49.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f25
    at: 51.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f26
    at: 53.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f27
    at: 55.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f28
    at: 57.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f29
    at: 59.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
  - name: f30
    at: 61.0
    shape: {circle: {radius: 1}}
    center: [0, 0, 10]
  - name: f31
    at: 63.0
    shape: {circle: {radius: 1}}
    center: [90000, 0, 10]
land: 66.0
