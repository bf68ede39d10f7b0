# Two attackers that travel together (they start 5 m apart, on the same side of P), eight
# defenders and three obstacles: the attackers join one group once within 3 m, and one team of
# eight herds them both, six on the group's arc and two on its second row (docs/evaluation.md,
# "Attackers that travel together").
# expect: success
name: two-attackers-together
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-15, 45], radius: 7.0710678}   # 5 sqrt(2): room for two trapped attackers
obstacles:
  - {center: [20, 25], size: [3, 3]}
  - {center: [-10, 20], size: [2, 4]}
  - {center: [30, -5], size: [3, 2]}
attackers:
  - {position: [42, 18], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [45, 14], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 3], [3, 4], [0, -4], [4, -2], [-3, -3], [1, 5], [5, 1], [-5, 0]]
herding: {approach: safe, spread_deg: 150}
