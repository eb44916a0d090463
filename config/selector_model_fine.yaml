# quadplan planner-selection model (scripts/quadplan recommend --train; README
# "Choosing a planner from the ECS"). Features are standardised with
# scaling.mean / scaling.scale before the kNN distance or the logistic score.
version: 1
method: knn
features: [density, clutter, structure]
scaling:
  mean: [0.11824672222222225, 0.0901772590916432, 0.36809799825617756]
  scale: [0.07429784651963661, 0.03277409792643687, 0.17831216985569737]
combos: [dispersion+gcopter, jps+gcopter, mpl+gcopter, rrt_star+gcopter]
registered:
  frontends: [dispersion, jps, mpl, rrt_star]
  backends: [gcopter]
knn: {k: 15, prior_maps: 1.0}
ecs_resolution: 0.05
stats:
  dispersion+gcopter: {maps: 45, success_rate: 0.6666666666666666, median_compute_ms: 103.50466300000001,
    median_traj_duration_s: 11.008583633343255}
  jps+gcopter: {maps: 45, success_rate: 0.8444444444444444, median_compute_ms: 148.591554, median_traj_duration_s: 11.095609682876919}
  mpl+gcopter: {maps: 45, success_rate: 0.8, median_compute_ms: 202.79092200000002, median_traj_duration_s: 11.389577827929829}
  rrt_star+gcopter: {maps: 45, success_rate: 0.7555555555555555, median_compute_ms: 236.306638, median_traj_duration_s: 10.466452037041062}
training_maps:
- type: maze
  seed: 84545642
  index: 0
  ecs: [0.1302, 0.157135, 0.380856]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 889664905
  index: 1
  ecs: [0.1285, 0.157135, 0.379864]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1751445152
  index: 2
  ecs: [0.1282, 0.157135, 0.379095]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 715518833
  index: 3
  ecs: [0.1245, 0.09513, 0.375602]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 755264364
  index: 6
  ecs: [0.1145, 0.088889, 0.365939]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 44045586
  index: 8
  ecs: [0.1103, 0.099381, 0.365254]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 698234375
  index: 9
  ecs: [0.1039, 0.09124, 0.356232]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1501897688
  index: 10
  ecs: [0.108, 0.099381, 0.361921]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1243235893
  index: 11
  ecs: [0.0993, 0.088388, 0.348565]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1651639781
  index: 12
  ecs: [0.1035, 0.09124, 0.355072]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1341791308
  index: 13
  ecs: [0.1021, 0.083679, 0.354677]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1518072085
  index: 14
  ecs: [0.0938, 0.088388, 0.341151]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1890526885
  index: 15
  ecs: [0.0937, 0.068002, 0.340582]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1991368405
  index: 17
  ecs: [0.0887, 0.085106, 0.334555]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1446986919
  index: 18
  ecs: [0.0894, 0.062107, 0.332075]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 241711181
  index: 19
  ecs: [0.0847, 0.068002, 0.327037]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 564037022
  index: 20
  ecs: [0.0736, 0.041667, 0.296705]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1429982022
  index: 21
  ecs: [0.0754, 0.051948, 0.301724]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 372672988
  index: 0
  ecs: [0.090311, 0.090121, 0.336244]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1129701093
  index: 2
  ecs: [0.105797, 0.083315, 0.250885]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 918986050
  index: 3
  ecs: [0.039167, 0.084327, 0.410218]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1714032320
  index: 4
  ecs: [0.041993, 0.068259, 0.359028]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 856807076
  index: 5
  ecs: [0.135367, 0.105227, 0.270364]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 148300689
  index: 7
  ecs: [0.241011, 0.097416, 0.230933]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1389552232
  index: 8
  ecs: [0.004434, 0.031257, 0.454474]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1669237617
  index: 9
  ecs: [0.242546, 0.120114, 0.252601]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1491063865
  index: 12
  ecs: [0.09801, 0.076222, 0.286386]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1946220410
  index: 14
  ecs: [0.054006, 0.0698, 0.393088]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 951112852
  index: 15
  ecs: [0.029018, 0.056028, 0.276723]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 2111030963
  index: 16
  ecs: [0.068023, 0.054005, 0.293823]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 728586333
  index: 17
  ecs: [0.164567, 0.132092, 0.398508]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1955253781
  index: 18
  ecs: [0.209075, 0.102699, 0.22651]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 773666311
  index: 19
  ecs: [0.127533, 0.107521, 0.311715]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1126619160
  index: 21
  ecs: [0.103204, 0.095755, 0.320984]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1537840554
  index: 22
  ecs: [0.174901, 0.130954, 0.348286]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1604960836
  index: 23
  ecs: [0.130688, 0.105777, 0.348844]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1116262279
  index: 24
  ecs: [0.057746, 0.086186, 0.375828]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 1934486270
  index: 1
  ecs: [0.008209, 0.036554, 1.0]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 1022398177
  index: 3
  ecs: [0.003193, 0.027459, 0.998552]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 924255066
  index: 7
  ecs: [0.004312, 0.021995, 0.999971]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1981474943
  index: 2
  ecs: [0.261648, 0.129032, 0.230069]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 785369219
  index: 3
  ecs: [0.26366, 0.127841, 0.251431]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1500110102
  index: 5
  ecs: [0.261444, 0.112066, 0.205325]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 480098769
  index: 6
  ecs: [0.279899, 0.129573, 0.21082]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1580574150
  index: 7
  ecs: [0.269041, 0.10243, 0.225894]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
held_out:
- {type: maze, seed: 740641276}
- {type: maze, seed: 1580469926}
- {type: maze, seed: 1630430094}
- {type: maze, seed: 2118281264}
- {type: obstacles, seed: 426084883}
- {type: obstacles, seed: 532382743}
- {type: obstacles, seed: 575086319}
- {type: obstacles, seed: 614104763}
- {type: obstacles, seed: 968349860}
- {type: obstacles, seed: 1212022884}
- {type: obstacles, seed: 1523352812}
- {type: obstacles, seed: 2059240630}
- {type: obstacles, seed: 2114760071}
- {type: real, seed: 1135276471}
source: {database: results.db, experiments: all, maps: 59, training_maps: 45, holdout: 0.3}
