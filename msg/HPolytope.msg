# H-polytope {x : n_i . x <= d_i}; normals are unit outward normals.
geometry_msgs/Vector3[] normals
float64[] offsets
