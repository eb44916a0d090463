<library path="lib/libquadplan_ros">
  <class name="quadplan/EcsNodelet" type="quadplan::EcsNodelet" base_class_type="nodelet::Nodelet">
    <description>Computes the Environment Complexity Signature of a PointCloud2 map.</description>
  </class>
  <class name="quadplan/MapGeneratorNodelet" type="quadplan::MapGeneratorNodelet" base_class_type="nodelet::Nodelet">
    <description>Generates maze / obstacle / real maps and publishes them latched.</description>
  </class>
</library>
