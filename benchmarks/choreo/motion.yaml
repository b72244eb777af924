show: bench-motion
drones: 1000
seed: 0
formations:
  - name: globe
    at: 45
    hold: 20
    shape: {sphere: {radius: 23}}
    center: [0, 0, 45]
    motion: {rotate: {axis: z, degrees: 180}, translate: {offset: [0, 0, 5]}}
land: 120
