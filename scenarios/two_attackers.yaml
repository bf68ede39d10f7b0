# Two attackers from opposite sides of P on an open field, six defenders: two teams of three,
# assigned by the minimum total distance to their arcs' slots once the attackers are sensed; both
# attackers end trapped in the one safe area, each by its team (docs/evaluation.md, "Several
# attackers").
# expect: success
name: two-attackers
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-30, 40], radius: 5}
obstacles: []
attackers:               # ids a1, a2 (an entry may give its own `id`)
  - {position: [25, 40], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-45, -20], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 3], [3, 4], [0, -4], [4, -2], [-3, -3], [1, 5]]
herding: {approach: safe}
