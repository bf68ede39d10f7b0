# A second attacker starts 95 m out, beyond the defenders' sensing radius (70 m): at first all six
# defenders would go for a1, but a team is never larger than the largest team the scenario was
# validated for (ceil(6 / 2) = 3), so three go and three wait at P; when a2 is sensed the teams are
# assigned again and the three spares take it.
# expect: success
name: late-attacker
dt: 0.01
duration: 180
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-30, 40], radius: 5}
obstacles: []
attackers:
  - {position: [30, 35], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
  - {position: [60, -73], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 3], [3, 4], [0, -4], [4, -2], [-3, -3], [1, 5]]
herding: {approach: safe}
