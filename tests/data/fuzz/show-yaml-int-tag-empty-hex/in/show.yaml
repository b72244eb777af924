show: x
drones: !!int 0x
