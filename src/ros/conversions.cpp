#include "quadplan/ros/conversions.h"

#include <cstring>

#include <ros/console.h>
#include <sensor_msgs/point_cloud2_iterator.h>

namespace quadplan {
namespace ros_conv {

sensor_msgs::PointCloud2 toCloudMsg(const std::vector<Vec3>& points, const std::string& frame) {
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = frame;
  sensor_msgs::PointCloud2Modifier mod(msg);
  mod.setPointCloud2FieldsByString(1, "xyz");
  mod.resize(points.size());
  sensor_msgs::PointCloud2Iterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
  for (const Vec3& p : points) {
    *x = static_cast<float>(p.x());
    *y = static_cast<float>(p.y());
    *z = static_cast<float>(p.z());
    ++x;
    ++y;
    ++z;
  }
  msg.height = 1;
  msg.width = static_cast<uint32_t>(points.size());
  msg.is_dense = true;
  return msg;
}

bool fromCloudMsg(const sensor_msgs::PointCloud2& msg, std::vector<Vec3>* points,
                  std::string* error) {
  points->clear();
  const sensor_msgs::PointField* f[3] = {nullptr, nullptr, nullptr};
  for (const auto& field : msg.fields) {
    if (field.name == "x") f[0] = &field;
    if (field.name == "y") f[1] = &field;
    if (field.name == "z") f[2] = &field;
  }
  const uint64_t n = static_cast<uint64_t>(msg.width) * msg.height;
  if (n == 0) return true;  // a valid empty cloud is an empty map
  if (!f[0] || !f[1] || !f[2]) {
    *error = "PointCloud2 has no x/y/z fields";
    return false;
  }
  for (auto* fi : f) {
    if (fi->datatype != sensor_msgs::PointField::FLOAT32 &&
        fi->datatype != sensor_msgs::PointField::FLOAT64) {
      *error = "PointCloud2 x/y/z fields must be FLOAT32 or FLOAT64";
      return false;
    }
    const uint32_t w = fi->datatype == sensor_msgs::PointField::FLOAT32 ? 4 : 8;
    if (fi->offset + w > msg.point_step) {
      *error = "PointCloud2 field offset beyond point_step";
      return false;
    }
  }
  if (msg.point_step == 0 || msg.row_step < static_cast<uint64_t>(msg.width) * msg.point_step ||
      msg.data.size() < static_cast<uint64_t>(msg.row_step) * msg.height) {
    *error = "PointCloud2 data size does not match width/height/point_step";
    return false;
  }
  points->reserve(n);
  for (uint32_t r = 0; r < msg.height; ++r)
    for (uint32_t c = 0; c < msg.width; ++c) {
      const uint8_t* base = &msg.data[static_cast<size_t>(r) * msg.row_step +
                                      static_cast<size_t>(c) * msg.point_step];
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        if (f[a]->datatype == sensor_msgs::PointField::FLOAT32) {
          float v;
          std::memcpy(&v, base + f[a]->offset, 4);
          p(a) = v;
        } else {
          double v;
          std::memcpy(&v, base + f[a]->offset, 8);
          p(a) = v;
        }
      }
      points->push_back(p);
    }
  return true;
}

geometry_msgs::Point toPoint(const Vec3& p) {
  geometry_msgs::Point m;
  m.x = p.x();
  m.y = p.y();
  m.z = p.z();
  return m;
}

Vec3 fromPoint(const geometry_msgs::Point& p) { return Vec3(p.x, p.y, p.z); }

geometry_msgs::Vector3 toVector3(const Vec3& v) {
  geometry_msgs::Vector3 m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}
Vec3 fromVector3(const geometry_msgs::Vector3& m) { return Vec3(m.x, m.y, m.z); }

quadplan::ECS toEcsMsg(const Ecs& e, const EcsParams& params) {
  quadplan::ECS m;
  m.density = e.density;
  m.clutter = e.clutter;
  m.structure = e.structure;
  m.occupied = e.occupied;
  m.voxels = e.voxels;
  m.resolution = params.grid.resolution;
  m.robot_radius = params.robot_radius;
  m.origin = toPoint(params.grid.origin);
  m.size.x = params.grid.size.x();
  m.size.y = params.grid.size.y();
  m.size.z = params.grid.size.z();
  return m;
}

void forwardLogToRosout() {
  setLogSink([](LogLevel level, const std::string& msg) {
    switch (level) {
      case LogLevel::kDebug: ROS_DEBUG_STREAM(msg); break;
      case LogLevel::kInfo: ROS_INFO_STREAM(msg); break;
      case LogLevel::kWarn: ROS_WARN_STREAM(msg); break;
      case LogLevel::kError: ROS_ERROR_STREAM(msg); break;
    }
  });
  setLogLevel(LogLevel::kDebug);  // rosout applies its own level
}

}  // namespace ros_conv
}  // namespace quadplan
