!custom 1
