show: x
drones: 2001-13-99
