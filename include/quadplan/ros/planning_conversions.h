// Path / Corridor <-> ROS messages, and rviz markers for them.
#pragma once

#include <map>
#include <string>

#include <visualization_msgs/MarkerArray.h>

#include "quadplan/SafeCorridor.h"
#include "quadplan/PlannedPath.h"
#include "quadplan/core/types.h"

namespace quadplan {
namespace ros_conv {

quadplan::PlannedPath toPathMsg(const Path& path);
Path fromPathMsg(const quadplan::PlannedPath& msg);

quadplan::HPolytope toPolytopeMsg(const Polytope& poly);
Polytope fromPolytopeMsg(const quadplan::HPolytope& msg);

// Polytopes and time windows only; the caller fills reference/status/timing.
quadplan::SafeCorridor toCorridorMsg(const Corridor& corridor);
Corridor fromCorridorMsg(const quadplan::SafeCorridor& msg);

void statsToMsg(const std::map<std::string, double>& stats, std::vector<std::string>* names,
                std::vector<double>* values);
std::map<std::string, double> statsFromMsg(const std::vector<std::string>& names,
                                           const std::vector<double>& values);

// rviz: the path as a line strip + points.
visualization_msgs::MarkerArray pathMarkers(const Path& path, const std::string& frame,
                                            const std::string& ns, float r, float g, float b);
// rviz: each polytope's edges as a line list (vertices by enumerating plane triples).
visualization_msgs::MarkerArray corridorMarkers(const Corridor& corridor,
                                                const std::string& frame);

// rviz: the trajectory sampled as a line strip coloured by speed (blue 0 -> red v_max).
visualization_msgs::MarkerArray trajectoryMarkers(const Trajectory& traj, const std::string& frame,
                                                  double v_max, double dt = 0.05);

}  // namespace ros_conv
}  // namespace quadplan
