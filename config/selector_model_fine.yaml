# quadplan planner-selection model (scripts/quadplan recommend --train; README
# "Choosing a planner from the ECS"). Features are standardised with
# scaling.mean / scaling.scale before the kNN distance or the logistic score.
version: 1
method: knn
features: [density, clutter, structure]
scaling:
  mean: [0.11141642968750003, 0.08595438438549403, 0.3855111347778053]
  scale: [0.07846123102191649, 0.03281488456221464, 0.19506595457593717]
combos: [dispersion+gcopter, jps+gcopter, mpl+gcopter, rrt_star+gcopter]
registered:
  frontends: [dispersion, jps, mpl, rrt_star]
  backends: [gcopter]
knn: {k: 9, prior_maps: 1.0}
ecs_resolution: 0.05
stats:
  dispersion+gcopter: {maps: 48, success_rate: 0.5833333333333334, median_compute_ms: 446.23724000000004,
    median_traj_duration_s: 10.653794770619328}
  jps+gcopter: {maps: 48, success_rate: 0.6666666666666666, median_compute_ms: 605.025603, median_traj_duration_s: 10.36536381162247}
  mpl+gcopter: {maps: 48, success_rate: 0.7291666666666666, median_compute_ms: 675.262913, median_traj_duration_s: 11.185108109657332}
  rrt_star+gcopter: {maps: 48, success_rate: 0.8125, median_compute_ms: 891.391226, median_traj_duration_s: 10.548331516324547}
training_maps:
- type: maze
  seed: 502629389
  index: 0
  ecs: [0.1303, 0.157135, 0.381044]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 242363514
  index: 1
  ecs: [0.1284, 0.157135, 0.379576]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 58807470
  index: 2
  ecs: [0.1282, 0.105263, 0.3789]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 31301631
  index: 3
  ecs: [0.1266, 0.105263, 0.377863]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1123216537
  index: 5
  ecs: [0.1169, 0.099381, 0.369226]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 500618911
  index: 6
  ecs: [0.1195, 0.108108, 0.373431]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1985609952
  index: 7
  ecs: [0.1217, 0.108108, 0.375616]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 733161672
  index: 8
  ecs: [0.1152, 0.108108, 0.36849]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 624984083
  index: 9
  ecs: [0.0999, 0.088388, 0.350726]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1105635281
  index: 10
  ecs: [0.1078, 0.105263, 0.360853]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 566086032
  index: 13
  ecs: [0.1059, 0.090909, 0.358593]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 438130759
  index: 14
  ecs: [0.1119, 0.108108, 0.36651]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1548004833
  index: 17
  ecs: [0.0931, 0.058913, 0.337809]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1430196186
  index: 18
  ecs: [0.0864, 0.06868, 0.329572]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 491286155
  index: 19
  ecs: [0.0883, 0.070175, 0.332814]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1667842450
  index: 20
  ecs: [0.0757, 0.041667, 0.303501]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: maze
  seed: 1607371885
  index: 21
  ecs: [0.0763, 0.068002, 0.307012]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 398389823
  index: 1
  ecs: [0.091212, 0.084497, 0.304175]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1472543166
  index: 2
  ecs: [0.045483, 0.052875, 0.274227]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1476182797
  index: 4
  ecs: [0.047329, 0.063135, 0.371479]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1086566942
  index: 5
  ecs: [0.009418, 0.032524, 0.299631]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 404447329
  index: 6
  ecs: [0.10112, 0.078446, 0.316613]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 2118399900
  index: 7
  ecs: [0.11172, 0.075112, 0.253815]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 285063104
  index: 9
  ecs: [0.047988, 0.047693, 0.32785]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1382750056
  index: 11
  ecs: [0.125261, 0.106525, 0.302748]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 864408482
  index: 12
  ecs: [0.12434, 0.090582, 0.308209]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 758659365
  index: 13
  ecs: [0.09087, 0.069928, 0.268322]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 953899423
  index: 14
  ecs: [0.139832, 0.108306, 0.342311]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1783989200
  index: 15
  ecs: [0.120209, 0.079088, 0.318087]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 638882859
  index: 16
  ecs: [0.139556, 0.093124, 0.297323]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 2117620491
  index: 17
  ecs: [0.117408, 0.112687, 0.354152]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1993280731
  index: 18
  ecs: [0.169496, 0.110013, 0.412822]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1331610186
  index: 19
  ecs: [0.021665, 0.062707, 0.390289]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 138442778
  index: 20
  ecs: [0.00157, 0.016541, 0.535106]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 1648493599
  index: 22
  ecs: [0.050637, 0.071044, 0.373888]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 869381358
  index: 23
  ecs: [0.141018, 0.098058, 0.298771]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 979087203
  index: 24
  ecs: [0.05304, 0.073947, 0.356922]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 820841465
  index: 25
  ecs: [0.034069, 0.063677, 0.41221]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 0.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 1353358678
  index: 1
  ecs: [0.005811, 0.025736, 0.999957]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 1326196914
  index: 2
  ecs: [0.011815, 0.054955, 1.0]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 1165543693
  index: 3
  ecs: [0.003326, 0.033355, 0.998609]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: real
  seed: 1996673622
  index: 7
  ecs: [0.006929, 0.029633, 1.0]
  success: {dispersion+gcopter: 1.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 1.0}
- type: obstacles
  seed: 2034881749
  index: 0
  ecs: [0.270293, 0.116891, 0.247064]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1766494744
  index: 1
  ecs: [0.296689, 0.110727, 0.174866]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 1.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1001731047
  index: 2
  ecs: [0.257368, 0.133259, 0.23968]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1491581721
  index: 4
  ecs: [0.307899, 0.129573, 0.270671]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 1.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 1335127784
  index: 6
  ecs: [0.32024, 0.117954, 0.177267]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
- type: obstacles
  seed: 330993799
  index: 7
  ecs: [0.252275, 0.134611, 0.225937]
  success: {dispersion+gcopter: 0.0, jps+gcopter: 0.0, mpl+gcopter: 0.0, rrt_star+gcopter: 0.0}
held_out:
- {type: maze, seed: 744261419}
- {type: maze, seed: 813686727}
- {type: maze, seed: 959305191}
- {type: maze, seed: 1052082533}
- {type: maze, seed: 1745754278}
- {type: obstacles, seed: 290954694}
- {type: obstacles, seed: 506515770}
- {type: obstacles, seed: 581747074}
- {type: obstacles, seed: 919152030}
- {type: obstacles, seed: 1671812729}
- {type: obstacles, seed: 1891261735}
source: {database: results.db, experiments: all, maps: 59, training_maps: 48, holdout: 0.3}
