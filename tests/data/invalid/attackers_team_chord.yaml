# expect: attackers_team_chord.yaml:13: herding.spread_deg (100) gives a neighbour chord 2 R_ad sin(Delta/(2N-2)) = 0.315484 below R_d^{d,u} (0.4): defenders in formation would repel each other (docs/paper.md G1) (a team of 4 of 7 defenders for 2 attackers)
name: several
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-30, 40], radius: 5}
obstacles: []
attackers:
  - {position: [25, 40], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [-45, -20], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders: {radius: 0.1, max_speed: 3.0, sensing_radius: 70, positions: [[-4, 3], [3, 4], [0, -4], [4, -2], [-3, -3], [1, 5], [5, 1]]}
herding:
  spread_deg: 100
