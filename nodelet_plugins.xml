<library path="lib/libquadplan_ros">
  <class name="quadplan/EcsNodelet" type="quadplan::EcsNodelet" base_class_type="nodelet::Nodelet">
    <description>Computes the Environment Complexity Signature of a PointCloud2 map.</description>
  </class>
  <class name="quadplan/MapGeneratorNodelet" type="quadplan::MapGeneratorNodelet" base_class_type="nodelet::Nodelet">
    <description>Generates maze / obstacle / real maps and publishes them latched.</description>
  </class>
  <class name="quadplan/FrontEndNodelet" type="quadplan::FrontEndNodelet" base_class_type="nodelet::Nodelet">
    <description>Front-end planner chosen by name: plan_request in, path out.</description>
  </class>
  <class name="quadplan/CorridorNodelet" type="quadplan::CorridorNodelet" base_class_type="nodelet::Nodelet">
    <description>Safe flight corridor: path in, corridor out.</description>
  </class>
  <class name="quadplan/BackEndNodelet" type="quadplan::BackEndNodelet" base_class_type="nodelet::Nodelet">
    <description>Back-end chosen by name + independent check: corridor in, trajectory out.</description>
  </class>
</library>
