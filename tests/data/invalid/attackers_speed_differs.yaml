# expect: attackers_speed_differs.yaml:10: attackers[1].max_speed (1.5) must equal attackers[0].max_speed (1): every attacker shares one model
name: several
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-30, 40], radius: 5}
obstacles: []
attackers:
  - {position: [25, 40], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-45, -20], radius: 0.1, max_speed: 1.5, sensing_radius: 10}
defenders: {radius: 0.1, max_speed: 3.0, sensing_radius: 70, positions: [[-4, 3], [3, 4], [0, -4], [4, -2]]}
