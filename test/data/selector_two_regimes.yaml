# quadplan planner-selection model (scripts/quadplan recommend --train; README
# "Choosing a planner from the ECS"). Features are standardised with
# scaling.mean / scaling.scale before the kNN distance or the logistic score.
version: 1
method: knn
features: [density, clutter, structure]
scaling:
  mean: [0.06311366880006222, 0.10381719130429692, 0.41476692049698516]
  scale: [0.060483542410366194, 0.09054245837112586, 0.3302344549042923]
combos: [jps+gcopter, rrt_star+gcopter]
registered:
  frontends: [jps, rrt_star]
  backends: [gcopter]
knn: {k: 3, prior_maps: 1.0}
stats:
  jps+gcopter: {maps: 40, success_rate: 0.575, median_compute_ms: 5.0, median_traj_duration_s: 10.0}
  rrt_star+gcopter: {maps: 40, success_rate: 0.425, median_compute_ms: 200.0, median_traj_duration_s: 10.0}
training_maps:
- type: synthetic
  seed: 0
  index: 0
  ecs: [0.002569, 0.00859, 0.05805]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 1
  index: 1
  ecs: [0.116432, 0.176531, 0.836683]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 2
  index: 2
  ecs: [0.014372, 0.024752, 0.13733]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 3
  index: 3
  ecs: [0.022734, 0.041926, 0.184978]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 4
  index: 4
  ecs: [0.012919, 0.031114, 0.127324]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 5
  index: 5
  ecs: [0.191253, 0.292564, 0.932427]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 6
  index: 6
  ecs: [0.020886, 0.037184, 0.14628]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 7
  index: 7
  ecs: [0.194692, 0.298006, 0.915699]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 8
  index: 8
  ecs: [0.026751, 0.05183, 0.210825]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 9
  index: 9
  ecs: [0.154655, 0.23259, 0.935348]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 10
  index: 10
  ecs: [0.011227, 0.018658, 0.111616]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 11
  index: 11
  ecs: [0.186293, 0.283583, 0.931505]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 12
  index: 12
  ecs: [0.008945, 0.028252, 0.098722]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 13
  index: 13
  ecs: [0.043743, 0.082212, 0.339084]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 14
  index: 14
  ecs: [0.020484, 0.047127, 0.164816]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 15
  index: 15
  ecs: [0.151741, 0.245181, 0.905116]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 16
  index: 16
  ecs: [0.025493, 0.046118, 0.202436]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 17
  index: 17
  ecs: [0.029267, 0.057869, 0.219467]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 18
  index: 18
  ecs: [0.026134, 0.044709, 0.21103]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 19
  index: 19
  ecs: [0.079931, 0.132155, 0.569351]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 20
  index: 20
  ecs: [0.005409, 0.02305, 0.075472]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 21
  index: 21
  ecs: [0.113396, 0.188515, 0.804058]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 22
  index: 22
  ecs: [0.025527, 0.04167, 0.226907]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 23
  index: 23
  ecs: [0.124739, 0.199245, 0.921698]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 24
  index: 24
  ecs: [0.023611, 0.051215, 0.167982]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 25
  index: 25
  ecs: [0.073857, 0.112484, 0.526677]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 26
  index: 26
  ecs: [0.006416, 0.026797, 0.05125]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 27
  index: 27
  ecs: [0.059352, 0.098884, 0.457934]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 28
  index: 28
  ecs: [0.028957, 0.057598, 0.213383]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 29
  index: 29
  ecs: [0.108997, 0.177614, 0.76557]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 30
  index: 30
  ecs: [0.020397, 0.03796, 0.172261]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 31
  index: 31
  ecs: [0.133907, 0.214243, 0.926152]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 32
  index: 32
  ecs: [0.016642, 0.028926, 0.141254]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 33
  index: 33
  ecs: [0.025082, 0.047238, 0.202386]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 34
  index: 34
  ecs: [0.023223, 0.042708, 0.163542]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 35
  index: 35
  ecs: [0.10555, 0.16243, 0.775913]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 36
  index: 36
  ecs: [0.011661, 0.025101, 0.127099]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 37
  index: 37
  ecs: [0.078594, 0.124868, 0.56756]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: synthetic
  seed: 38
  index: 38
  ecs: [0.014423, 0.0235, 0.128298]
  success: {jps+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: synthetic
  seed: 39
  index: 39
  ecs: [0.184285, 0.287687, 0.937196]
  success: {jps+gcopter: 0.0, rrt_star+gcopter: 1.0}
held_out: []
source: {database: test_selection.two_regime_model}
