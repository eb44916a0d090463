# quadplan planner-selection model (scripts/quadplan recommend --train; README
# "Choosing a planner from the ECS"). Features are standardised with
# scaling.mean / scaling.scale before the kNN distance or the logistic score.
version: 1
method: knn
features: [density, clutter, structure]
scaling:
  mean: [0.08809114999999998, 0.07825417646891362, 0.688299608010852]
  scale: [0.06445289929962422, 0.031234510442075314, 0.17968015801570644]
combos: [astar+altro, astar+gcopter, dispersion+altro, dispersion+gcopter, jps+altro, jps+gcopter, mpl+altro,
  mpl+gcopter, rrt_star+altro, rrt_star+gcopter, sst+altro, sst+gcopter]
registered:
  frontends: [astar, dispersion, jps, mpl, rrt_star, sst]
  backends: [altro, gcopter]
knn: {k: 15, prior_maps: 1.0}
stats:
  astar+altro: {maps: 40, success_rate: 0.875, median_compute_ms: 378.720671, median_traj_duration_s: 17.899999999999984}
  astar+gcopter: {maps: 40, success_rate: 0.9, median_compute_ms: 311.23645350000004, median_traj_duration_s: 9.720819646534217}
  dispersion+altro: {maps: 40, success_rate: 0.0, median_compute_ms: 589.14741, median_traj_duration_s: null}
  dispersion+gcopter: {maps: 40, success_rate: 0.0, median_compute_ms: 567.683457, median_traj_duration_s: null}
  jps+altro: {maps: 40, success_rate: 0.925, median_compute_ms: 237.55398150000002, median_traj_duration_s: 18.699999999999996}
  jps+gcopter: {maps: 40, success_rate: 1.0, median_compute_ms: 109.5399415, median_traj_duration_s: 10.096755717477402}
  mpl+altro: {maps: 40, success_rate: 0.1, median_compute_ms: 503.2495275, median_traj_duration_s: 8.499999999999986}
  mpl+gcopter: {maps: 40, success_rate: 0.1, median_compute_ms: 539.9630595000001, median_traj_duration_s: 7.927451700061225}
  rrt_star+altro: {maps: 40, success_rate: 0.9, median_compute_ms: 698.578118, median_traj_duration_s: 17.449999999999978}
  rrt_star+gcopter: {maps: 40, success_rate: 0.875, median_compute_ms: 639.116187, median_traj_duration_s: 10.162218444523868}
  sst+altro: {maps: 40, success_rate: 0.0, median_compute_ms: 711.587203, median_traj_duration_s: null}
  sst+gcopter: {maps: 40, success_rate: 0.425, median_compute_ms: 617.598831, median_traj_duration_s: 7.784817390817304}
training_maps:
- type: maze
  seed: 1610571084
  index: 0
  ecs: [0.1305, 0.157135, 0.755939]
  success: {astar+altro: 0.0, astar+gcopter: 0.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 547292766
  index: 5
  ecs: [0.119, 0.105263, 0.734874]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 1981529960
  index: 7
  ecs: [0.1154, 0.105263, 0.730936]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 1921587207
  index: 8
  ecs: [0.1118, 0.105263, 0.721377]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 1206222365
  index: 9
  ecs: [0.1056, 0.099381, 0.705492]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 1568819336
  index: 13
  ecs: [0.0946, 0.089443, 0.678118]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: maze
  seed: 327621955
  index: 14
  ecs: [0.1072, 0.09513, 0.709888]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 58155289
  index: 15
  ecs: [0.0973, 0.0625, 0.681398]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: maze
  seed: 1298636967
  index: 16
  ecs: [0.0918, 0.068966, 0.665577]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: maze
  seed: 1263361786
  index: 17
  ecs: [0.0918, 0.083333, 0.665577]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 1.0, mpl+gcopter: 1.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 1130044840
  index: 21
  ecs: [0.0896, 0.068002, 0.656808]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: maze
  seed: 1369787523
  index: 23
  ecs: [0.084, 0.051282, 0.63869]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: obstacles
  seed: 102545380
  index: 0
  ecs: [0.107974, 0.100631, 0.623724]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 0.0, rrt_star+gcopter: 0.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 304419988
  index: 1
  ecs: [0.165059, 0.133631, 0.52623]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 0.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 0.0, rrt_star+gcopter: 0.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1305733840
  index: 5
  ecs: [0.150039, 0.11094, 0.523431]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 0.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 2103943231
  index: 6
  ecs: [0.087205, 0.08213, 0.470913]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1970023056
  index: 7
  ecs: [0.016327, 0.054595, 0.622037]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 1.0, mpl+gcopter: 1.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 776322352
  index: 8
  ecs: [0.078382, 0.075218, 0.537151]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 104434610
  index: 9
  ecs: [0.245353, 0.103005, 0.389989]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 0.0, rrt_star+gcopter: 0.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 291559911
  index: 10
  ecs: [0.0848, 0.081514, 0.627925]
  success: {astar+altro: 0.0, astar+gcopter: 0.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 0.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 230543335
  index: 11
  ecs: [0.050286, 0.075755, 0.588255]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: obstacles
  seed: 2075300862
  index: 12
  ecs: [0.168506, 0.096003, 0.476879]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1621510993
  index: 13
  ecs: [0.065018, 0.067651, 0.494402]
  success: {astar+altro: 0.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 0.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1006906839
  index: 15
  ecs: [0.12167, 0.098295, 0.535498]
  success: {astar+altro: 0.0, astar+gcopter: 0.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 321914209
  index: 16
  ecs: [0.027795, 0.057027, 0.619572]
  success: {astar+altro: 0.0, astar+gcopter: 0.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: obstacles
  seed: 1138361321
  index: 17
  ecs: [0.166955, 0.092253, 0.494175]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1915706830
  index: 19
  ecs: [0.014971, 0.049386, 0.697749]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: obstacles
  seed: 691750417
  index: 20
  ecs: [0.006413, 0.028995, 0.648682]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: obstacles
  seed: 173119979
  index: 21
  ecs: [0.182918, 0.113961, 0.447867]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1628469372
  index: 22
  ecs: [0.187432, 0.085907, 0.52689]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 0.0, rrt_star+gcopter: 0.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: obstacles
  seed: 1994130961
  index: 23
  ecs: [0.226222, 0.142134, 0.524131]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 0.0}
- type: real
  seed: 1621786387
  index: 0
  ecs: [0.002573, 0.057544, 1.0]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 1.0, mpl+gcopter: 1.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 293243030
  index: 1
  ecs: [0.016864, 0.020777, 0.990097]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 1.0, mpl+gcopter: 1.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 331746346
  index: 3
  ecs: [0.012349, 0.037844, 0.992955]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 167579167
  index: 5
  ecs: [0.00254, 0.041487, 1.0]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 1611205969
  index: 6
  ecs: [0.002039, 0.066336, 1.0]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 689943717
  index: 7
  ecs: [0.021229, 0.029851, 0.987988]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 752802927
  index: 8
  ecs: [0.064421, 0.054841, 0.846215]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 458412406
  index: 10
  ecs: [0.00716, 0.03992, 0.994553]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
- type: real
  seed: 1398061276
  index: 11
  ecs: [0.002546, 0.041577, 1.0]
  success: {astar+altro: 1.0, astar+gcopter: 1.0, dispersion+altro: 0.0, dispersion+gcopter: 0.0, jps+altro: 1.0,
    jps+gcopter: 1.0, mpl+altro: 0.0, mpl+gcopter: 0.0, rrt_star+altro: 1.0, rrt_star+gcopter: 1.0, sst+altro: 0.0,
    sst+gcopter: 1.0}
held_out:
- {type: maze, seed: 355667899}
- {type: maze, seed: 477633504}
- {type: maze, seed: 540986603}
- {type: maze, seed: 678794192}
- {type: maze, seed: 892773890}
- {type: maze, seed: 1467183552}
- {type: maze, seed: 1489470499}
- {type: maze, seed: 1608056664}
- {type: maze, seed: 1631704787}
- {type: maze, seed: 1772436770}
- {type: maze, seed: 1939958270}
- {type: maze, seed: 2133242219}
- {type: obstacles, seed: 437498839}
- {type: obstacles, seed: 564692817}
- {type: obstacles, seed: 741419320}
- {type: obstacles, seed: 1337853224}
- {type: obstacles, seed: 2021971339}
- {type: real, seed: 579096095}
- {type: real, seed: 1033172475}
- {type: real, seed: 1094902303}
- {type: real, seed: 1570689910}
- {type: real, seed: 2135758388}
source: {database: results.db, experiments: all, maps: 62, training_maps: 40, holdout: 0.3}
