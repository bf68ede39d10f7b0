# expect: attackers_too_few_defenders.yaml:11: defenders.positions has 3 defender(s) for 2 attackers; each attacker's arc needs a team of at least 2 (N >= 4)
name: several
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-30, 40], radius: 5}
obstacles: []
attackers:
  - {position: [25, 40], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-45, -20], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders: {radius: 0.1, max_speed: 3.0, sensing_radius: 70, positions: [[-4, 3], [3, 4], [0, -4]]}
