# S lies on the far side of P from the attacker (angle at P ~ 180 deg). The formation field ignores
# P, so the paper's controller herds the attacker straight through the protected area on its way
# to S (docs/paper.md G8).
# Measured: breach at t ~ 46 s, then herded into S at ~87 s; R_ad also broken (G6).
# expect: failure herded=true breached=true violated=R_ad
name: behind-protected
dt: 0.01
duration: 150
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-2, -45], radius: 5}
obstacles:
  - {center: [12, 20], size: [3, 3]}
  - {center: [-10, -20], size: [3, 4]}
attacker: {position: [3, 45], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70
  positions: [[-4, 4], [4, 4], [0, -4]]
