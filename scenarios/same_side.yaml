# Attacker and S on the same side of P (angle at P below 90 deg), a wide obstacle in the way:
# the formation turns the attacker back north before it gets close.
# The paper's controller succeeds (T_s ~ 79 s).
# expect: success
name: same-side
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [30, 55], radius: 5}
obstacles:
  - {center: [5, 30], size: [6, 2]}
  - {center: [20, 20], size: [3, 3]}
  - {center: [-8, 12], size: [2, 4]}
  - {center: [24, 40], size: [2, 2]}
attacker: {position: [0, 50], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-3, 3], [3, 3], [0, -3]]
