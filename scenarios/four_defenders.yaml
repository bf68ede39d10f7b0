# The paper's city with four defenders: a wider arc (Delta = 150 deg >= the chord bound of
# docs/paper.md G1, 128 deg for N = 4) herds the attacker round the same obstacles.
# expect: success
name: four-defenders
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-5, 60], radius: 5}
obstacles:
  - {center: [10, 23], size: [2, 3]}
  - {center: [-6, 18], size: [3, 4]}
  - {center: [11, 5], size: [2, 2]}
  - {center: [15, 43], size: [3, 3]}
  - {center: [-2, 45], size: [3, 4]}
  - {center: [12, 60], size: [4, 3]}
attacker: {position: [20, 48], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-10, 16], [6, 2], [-5, -1], [3, -3]]
herding:
  spread_deg: 150
