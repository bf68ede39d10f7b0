# Another city: a loose grid of blocks between P and S, the attacker coming from the north-west
# and S to the west.
# The paper's controller succeeds (T_s ~ 79 s).
# expect: success
name: downtown-grid
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-45, 20], radius: 5}
obstacles:
  - {center: [-12, 18], size: [4, 4]}
  - {center: [-28, 32], size: [3, 5]}
  - {center: [-30, 8], size: [5, 3]}
  - {center: [-6, 40], size: [3, 3]}
  - {center: [10, 24], size: [4, 2]}
  - {center: [-24, 54], size: [4, 4]}
attacker: {position: [-15, 60], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[3, 3], [-3, 2], [0, -3]]
