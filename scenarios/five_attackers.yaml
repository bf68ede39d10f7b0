# Five attackers round P, two of them together (a1 and a2 start 6 m apart), fifteen defenders
# (teams of three) and four obstacles; S of radius 5 sqrt(5) holds five trapped attackers
# (docs/evaluation.md, "Attackers that travel together").
# expect: success
name: five-attackers
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-40, 35], radius: 11.18034}
obstacles:
  - {center: [20, 20], size: [3, 3]}
  - {center: [-20, 15], size: [2, 4]}
  - {center: [10, -25], size: [4, 2]}
  - {center: [-25, -20], size: [3, 3]}
attackers:
  - {position: [45, 25], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [48, 20], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [25, -45], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-50, -15], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-5, -55], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 3], [3, 4], [0, -4], [4, -2], [-3, -3], [1, 5], [5, 1], [-5, 0], [2, -5],
              [6, 4], [-6, 4], [-6, -4], [6, -5], [0, 7], [-2, -7]]
herding: {approach: safe}
