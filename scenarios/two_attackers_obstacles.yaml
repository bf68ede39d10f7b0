# The paper's six obstacles and safe area with two attackers, one from the paper's start and one
# from the south-east, and six defenders round P.
# expect: success
name: two-attackers-obstacles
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
attackers:
  - {id: north, position: [20, 48], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {id: east, position: [45, -10], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-10, 16], [6, 2], [-5, -1], [4, -3], [-3, 4], [2, 6]]
herding: {approach: safe}
