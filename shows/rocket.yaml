# A mesh (shows/rocket.glb, y-up as glTF models are, so it stands upright facing the
# audience with the default plane: xz) flown as a surface and then as a solid volume.
# Colours come from the mesh's per-face colours: red nose, white body, blue fins.
show: rocket
drones: 100
seed: 0
home:
  spacing: 3.0
limits:
  min_separation: 1.5
formations:
  - name: rocket-surface
    at: 28.0
    hold: 3.0
    shape: {mesh: rocket.glb, fill: surface}
    size: 32
    center: [0, 0, 24]
  - name: rocket-volume
    at: 46.0
    hold: 3.0
    shape: {mesh: rocket.glb, fill: volume}
    size: 32
    center: [0, 0, 24]
    rotate: [0, 0, 30]
land: 90.0
