# Three attackers round P, nine defenders (three teams of three) and four obstacles.
# expect: success
name: three-attackers
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-40, 30], radius: 8}   # room for three trapped attackers
obstacles:
  - {center: [20, 20], size: [3, 3]}
  - {center: [-20, 15], size: [2, 4]}
  - {center: [10, -25], size: [4, 2]}
  - {center: [-25, -20], size: [3, 3]}
attackers:
  - {position: [40, 30], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [30, -40], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-50, -15], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 3], [3, 4], [0, -4], [4, -2], [-3, -3], [1, 5], [5, 1], [-5, 0], [2, -5]]
herding: {approach: safe}
