# The attacker comes from the east, with S to the north: the defenders must circle round the
# attacker to reach their slots on its far side.
# The paper's controller herds it into S but fails strictly: a defender circling round the
# attacker to its slot cuts within R_d^{a,m} (R_ad ratio ~1.9, docs/paper.md G6).
# expect: failure herded=true breached=false violated=R_ad
name: from-east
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
attacker: {position: [55, 0], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-10, 16], [6, 2], [-5, -1]]
