# Sec. VII of Chipade & Panagou (ACC 2019) with differential-drive defenders: unicycles that turn
# at most 2 rad/s, steered by point-offset feedback linearisation 0.05 m ahead of the axle
# (docs/architecture.md, "Dynamics"). They start facing east (initial_heading 0). The paper's
# controller still herds the attacker, every critical ratio < 1: T_s = 82.0 s (74.2 s for single
# integrators).
# expect: success
name: paper-unicycle
dt: 0.01                 # s
duration: 150            # s of simulated time
protected_area: {center: [0, 0], radius: 2}
safe_area: {center: [-5, 60], radius: 5}
obstacles:               # axis-aligned rectangles, size = [width, height]
  - {center: [10, 23], size: [2, 3]}
  - {center: [-6, 18], size: [3, 4]}
  - {center: [11, 5], size: [2, 2]}
  - {center: [15, 43], size: [3, 3]}
  - {center: [-2, 45], size: [3, 4]}
  - {center: [12, 60], size: [4, 3]}
attacker: {position: [20, 48], radius: 0.1, max_speed: 1.0, sensing_radius: 10}
defenders:
  radius: 0.1
  max_speed: 3.0
  sensing_radius: 70     # rho_d^s, around the protected area
  positions: [[-10, 16], [6, 2], [-5, -1]]   # ids d1, d2, d3 in this order
herding:                 # every key defaults to the values of docs/paper.md
  spread_deg: 100        # Delta
dynamics:
  defenders: {model: unicycle, max_turn_rate: 2.0, offset: 0.05, initial_heading: 0.0}
