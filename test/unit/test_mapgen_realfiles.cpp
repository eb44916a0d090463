// Real-map cropping on the shipped scans (<shared>/realmaps: $QUADPLAN_SHARED_DIR, else
// QP_SOURCE_DIR/../shared; a skip without them, a failure in CI). Needs the cloud
// reader quadplan::loadCloud (map/cloud_io.h, written in parallel): until that header exists
// the test compiles to a skip; GTEST_SKIP also when the data directory is absent.
#include <gtest/gtest.h>

#include <fstream>

#include "quadplan/mapgen/mapgen.h"
#include "test_util.h"

#if __has_include("quadplan/map/cloud_io.h")
#include "quadplan/map/cloud_io.h"
#define QP_MAPGEN_HAVE_CLOUD_IO 1
#endif

using namespace quadplan;

TEST(RealMapFiles, CropsEveryShippedScan) {
#ifndef QP_MAPGEN_HAVE_CLOUD_IO
  GTEST_SKIP() << "quadplan/map/cloud_io.h not available yet";
#else
  const std::string dir = testing_util::sharedDir() + "realmaps/";
  QP_REQUIRE_REAL_MAPS(std::ifstream(dir + "README.md").good(), "real maps at " + dir);
  MapGenHooks hooks;
  hooks.loader = [](const std::string& path) { return loadCloud(path); };
  for (const char* name :
       {"forest_tls_lonestar_pdal.pcd", "forest_als_bcts1_lasR.pcd",
        "urban_als_ahn_2386_9702.pcd", "street_pandar64_pjlab.pcd",
        "indoor_corridor_octomap_geb079.pcd", "indoor_room_pcl_room_scan1.pcd"}) {
    MapGenParams params;
    params.real.cloud = dir + name;
    auto r = generateMap("real", 1, params, nullptr, hooks);
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    const GeneratedMap& m = r.value;
    EXPECT_GE(m.info.at("window_points"), params.real.min_points) << name;
    EXPECT_GE(m.info.at("occupied_fraction"), params.real.min_occupied_fraction) << name;
    const Box box{params.box.origin, params.box.origin + params.box.size};
    double zmin = INFINITY;
    for (const Vec3& p : m.points) {
      ASSERT_TRUE(box.contains(p)) << name;
      zmin = std::min(zmin, p.z());
    }
    EXPECT_LT(zmin, 0.5) << name << ": the ground should lie at the bottom of the window";
    // Same seed, same map.
    auto again = generateMap("real", 1, params, nullptr, hooks);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again.value.points, m.points) << name;
  }
#endif
}
