# A 6 m x 4 m room at 0.1 m a cell: a wall at x = 2.0 with a 1 m door, a line of
# occupied cells one cell wide (y from 0 to 0.1, x from 3.0 to 4.6) and a patch of
# unknown cells (grey) in the upper right. Written as ROS map_server writes maps.
image: room.pgm
resolution: 0.1
origin: [-1.0, -1.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
