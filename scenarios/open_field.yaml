# No obstacles: the formation field is the straight attractive field to S, so the arc pushes the
# attacker along the line to r_s. Shows the arc and the trap alone.
# expect: success
name: open-field
dt: 0.01
duration: 120
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-30, 40], radius: 5}
obstacles: []
attacker: {position: [25, 40], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 3], [3, 4], [0, -4]]
