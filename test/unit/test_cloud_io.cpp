#include <gtest/gtest.h>

#include "test_util.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include "quadplan/core/atomic_file.h"
#include "quadplan/core/log.h"
#include "quadplan/core/rng.h"
#include "quadplan/map/cloud_io.h"

using namespace quadplan;
namespace fs = std::filesystem;

namespace {

// Per-test scratch directory named after the test, removed afterwards. In /dev/shm when there
// is one (the corruption test writes thousands of small files; on a disk file system under
// load that alone takes seconds), else in /tmp.
class CloudIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) && access("/dev/shm", W_OK) == 0
                              ? fs::path("/dev/shm")
                              : fs::temp_directory_path();
    dir_ = base / ("quadplan_cloud_io_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& file) const { return (dir_ / file).string(); }
  fs::path dir_;
};

std::vector<Vec3> randomPoints(int n, uint64_t seed, double half_extent = 50.0) {
  Rng rng(seed);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    pts.emplace_back(rng.uniform(-half_extent, half_extent), rng.uniform(-half_extent, half_extent),
                     rng.uniform(-half_extent, half_extent));
  }
  return pts;
}

std::vector<Vec3> roundedToFloat(const std::vector<Vec3>& pts) {
  std::vector<Vec3> out;
  for (const Vec3& p : pts) {
    out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z()));
  }
  return out;
}

void writeBytes(const std::string& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << p;
}

std::string readBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string garbage(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng.integer(0, 255));
  return s;
}

std::string f32(float v) {
  std::string s(4, '\0');
  std::memcpy(s.data(), &v, 4);
  return s;
}
std::string f64(double v) {
  std::string s(8, '\0');
  std::memcpy(s.data(), &v, 8);
  return s;
}
std::string f32be(float v) {
  std::string s = f32(v);
  std::reverse(s.begin(), s.end());
  return s;
}

// Expects a failure with the given status and a one-line message naming the file.
void expectFailure(const Result<std::vector<Vec3>>& r, Status status, const std::string& file) {
  EXPECT_FALSE(r.ok()) << file;
  EXPECT_EQ(r.status, status) << file << ": " << r.message;
  EXPECT_NE(r.message.find(file), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find('\n'), std::string::npos) << r.message;
  EXPECT_TRUE(r.value.empty());
}

// Captures quadplan log lines of level >= kWarn while alive.
class WarnCapture {
 public:
  WarnCapture() {
    prev_ = setLogSink([this](LogLevel l, const std::string& m) {
      if (l >= LogLevel::kWarn) lines.push_back(m);
    });
  }
  ~WarnCapture() { setLogSink(prev_); }
  std::vector<std::string> lines;

 private:
  LogSink prev_;
};

const char* kPcdXyzHeader =
    "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
    "TYPE F F F\nCOUNT 1 1 1\n";

std::string pcdHeader(int points, const std::string& data) {
  return std::string(kPcdXyzHeader) + "WIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " +
         data + "\n";
}

using VoxelSet = std::set<std::tuple<int64_t, int64_t, int64_t>>;
std::tuple<int64_t, int64_t, int64_t> voxelOf(const Vec3& p, double res) {
  // OctoMap's own convention: floor(coordinate * (1 / resolution)).
  const double f = 1.0 / res;
  return {static_cast<int64_t>(std::floor(p.x() * f)), static_cast<int64_t>(std::floor(p.y() * f)),
          static_cast<int64_t>(std::floor(p.z() * f))};
}

}  // namespace

// --- extensions --------------------------------------------------------------------------

TEST(CloudFormat, FromExtensionCaseInsensitive) {
  CloudFormat f;
  ASSERT_TRUE(cloudFormatFromPath("a/b.pcd", &f));
  EXPECT_EQ(f, CloudFormat::kPcd);
  ASSERT_TRUE(cloudFormatFromPath("scan.compressed.PCD", &f));
  EXPECT_EQ(f, CloudFormat::kPcd);
  ASSERT_TRUE(cloudFormatFromPath("m.Ply", &f));
  EXPECT_EQ(f, CloudFormat::kPly);
  ASSERT_TRUE(cloudFormatFromPath("m.bt", &f));
  EXPECT_EQ(f, CloudFormat::kOctomapBt);
  ASSERT_TRUE(cloudFormatFromPath("m.OT", &f));
  EXPECT_EQ(f, CloudFormat::kOctomapOt);
  ASSERT_TRUE(cloudFormatFromPath("000000.bin", &f));
  EXPECT_EQ(f, CloudFormat::kKittiBin);
  for (const char* p : {"a.xyz", "a.TXT", "a.csv"}) {
    ASSERT_TRUE(cloudFormatFromPath(p, &f)) << p;
    EXPECT_EQ(f, CloudFormat::kXyz);
  }
  f = CloudFormat::kPly;
  for (const char* p : {"a.las", "a", "", "dir.pcd/file", "a.pcd.bak", "a."}) {
    EXPECT_FALSE(cloudFormatFromPath(p, &f)) << p;
  }
  EXPECT_EQ(f, CloudFormat::kPly);  // untouched on failure
}

// --- round trips -------------------------------------------------------------------------

struct RoundTripCase {
  const char* file;
  bool ascii;
  bool compressed;
  bool keeps_double;  // XYZ text keeps doubles, every other format stores float32
};

class CloudIoRoundTrip : public CloudIo, public ::testing::WithParamInterface<RoundTripCase> {};

TEST_P(CloudIoRoundTrip, PointsComeBackExactly) {
  const RoundTripCase c = GetParam();
  const auto pts = randomPoints(1001, 7);
  CloudSaveOptions opt;
  opt.ascii = c.ascii;
  opt.pcd_compressed = c.compressed;
  const std::string p = path(c.file);
  auto w = saveCloud(p, pts, opt);
  ASSERT_TRUE(w.ok()) << w.message;
  CloudLoadStats st;
  auto r = loadCloud(p, &st);
  ASSERT_TRUE(r.ok()) << r.message;
  // Binary float32 is exact after rounding; the text writers use round-trip digits, so text
  // variants must also give back exactly the stored float (or double).
  const auto expected = c.keeps_double ? pts : roundedToFloat(pts);
  ASSERT_EQ(r.value.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(r.value[i], expected[i]) << "point " << i;
    ASSERT_LE((r.value[i] - pts[i]).cwiseAbs().maxCoeff(), 50.0 * 6e-8);  // float precision
  }
  EXPECT_EQ(st.points_read, 1001);
  EXPECT_EQ(st.non_finite_dropped, 0);
  EXPECT_EQ(r.stats.at("points_read"), 1001.0);
  EXPECT_EQ(r.stats.at("non_finite_dropped"), 0.0);
}

TEST_P(CloudIoRoundTrip, EmptyCloudIsValidAndEmpty) {
  const RoundTripCase c = GetParam();
  CloudSaveOptions opt;
  opt.ascii = c.ascii;
  opt.pcd_compressed = c.compressed;
  const std::string p = path(c.file);
  auto w = saveCloud(p, {}, opt);
  ASSERT_TRUE(w.ok()) << w.message;
  auto r = loadCloud(p);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.value.empty());
  EXPECT_EQ(r.stats.at("points_read"), 0.0);
}

INSTANTIATE_TEST_SUITE_P(AllFormats, CloudIoRoundTrip,
                         ::testing::Values(RoundTripCase{"c.pcd", false, false, false},
                                           RoundTripCase{"c.pcd", true, false, false},
                                           RoundTripCase{"c.pcd", false, true, false},
                                           RoundTripCase{"c.ply", false, false, false},
                                           RoundTripCase{"c.ply", true, false, false},
                                           RoundTripCase{"c.xyz", false, false, true},
                                           RoundTripCase{"c.csv", false, false, true}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           n = n.substr(n.find('.') + 1);
                           return n + (info.param.keeps_double ? "_text"
                                       : info.param.ascii      ? "_ascii"
                                       : info.param.compressed ? "_compressed"
                                                               : "_binary");
                         });

TEST_F(CloudIo, KittiRoundTripAndLayout) {
  const auto pts = randomPoints(333, 11);
  const std::string p = path("scan.bin");
  ASSERT_TRUE(saveCloud(p, pts).ok());
  const std::string bytes = readBytes(p);
  ASSERT_EQ(bytes.size(), 333u * 16u);
  float first[4];
  std::memcpy(first, bytes.data(), 16);
  EXPECT_EQ(first[0], static_cast<float>(pts[0].x()));
  EXPECT_EQ(first[3], 0.0f);  // reflectance
  auto r = loadCloud(p);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value, roundedToFloat(pts));
  // Empty clouds have no KITTI representation (a zero-byte file is an error on load).
  auto e = saveCloud(path("empty.bin"), {});
  EXPECT_EQ(e.status, Status::kInvalidInput);
}

TEST_F(CloudIo, OctomapRoundTripIsTheVoxelSet) {
  for (const double res : {0.1, 0.123456789}) {
    for (const char* file : {"m.bt", "m.ot"}) {
      const auto pts = randomPoints(2000, 3, 4.0);  // dense enough to share voxels and prune
      CloudSaveOptions opt;
      opt.octomap_resolution = res;
      const std::string p = path(file);
      auto w = saveCloud(p, pts, opt);
      ASSERT_TRUE(w.ok()) << w.message;
      auto r = loadCloud(p);
      ASSERT_TRUE(r.ok()) << r.message;
      VoxelSet expected, got;
      for (const Vec3& q : pts) expected.insert(voxelOf(q, res));
      std::map<std::tuple<int64_t, int64_t, int64_t>, Vec3> centre;
      for (const Vec3& q : r.value) {
        got.insert(voxelOf(q, res));
        centre[voxelOf(q, res)] = q;
      }
      EXPECT_EQ(got.size(), r.value.size()) << "duplicate centres, " << file << " res " << res;
      EXPECT_EQ(got, expected) << file << " res " << res;
      for (const Vec3& q : pts) {
        auto it = centre.find(voxelOf(q, res));
        ASSERT_NE(it, centre.end());
        EXPECT_LE((it->second - q).cwiseAbs().maxCoeff(), 0.5 * res + 1e-9) << file;
      }
    }
  }
}

TEST_F(CloudIo, OctomapPrunedLeavesExpandToFinestVoxels) {
  // A 2x2x2 block aligned to a depth-15 node and a 4x4x4 block aligned to a depth-14 node:
  // OctoMap prunes both into single leaves; loading must give back all 8 + 64 voxel centres.
  const double res = 0.25;
  std::vector<Vec3> pts;
  VoxelSet expected;
  auto addBlock = [&](int i0, int j0, int k0, int n) {
    for (int i = i0; i < i0 + n; ++i)
      for (int j = j0; j < j0 + n; ++j)
        for (int k = k0; k < k0 + n; ++k) {
          pts.emplace_back((i + 0.5) * res, (j + 0.5) * res, (k + 0.5) * res);
          expected.insert({i, j, k});
        }
  };
  addBlock(0, 0, 0, 2);
  for (const char* file : {"p.bt", "p.ot"}) {
    CloudSaveOptions opt;
    opt.octomap_resolution = res;
    ASSERT_TRUE(saveCloud(path(file), pts, opt).ok());
    // Pruned: root + the 15-node chain down to the depth-15 leaf, no depth-16 children.
    EXPECT_NE(readBytes(path(file)).find("\nsize 16\n"), std::string::npos) << file;
  }
  addBlock(8, -4, 4, 4);
  for (const char* file : {"p.bt", "p.ot"}) {
    CloudSaveOptions opt;
    opt.octomap_resolution = res;
    ASSERT_TRUE(saveCloud(path(file), pts, opt).ok());
    auto r = loadCloud(path(file));
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.value.size(), 72u) << file;
    VoxelSet got;
    for (const Vec3& q : r.value) {
      got.insert(voxelOf(q, res));
      const Vec3 frac = q / res - (q / res).array().floor().matrix();
      EXPECT_NEAR(frac.x(), 0.5, 1e-9);  // exact voxel centres
    }
    EXPECT_EQ(got, expected) << file;
  }
}

TEST_F(CloudIo, SaveRejectsBadInput) {
  std::vector<Vec3> pts = randomPoints(10, 1);
  EXPECT_EQ(saveCloud(path("a.las"), pts).status, Status::kInvalidInput);
  pts[4].y() = std::numeric_limits<double>::quiet_NaN();
  for (const char* f : {"a.pcd", "a.ply", "a.bin", "a.xyz", "a.bt"}) {
    auto r = saveCloud(path(f), pts);
    EXPECT_EQ(r.status, Status::kInvalidInput) << f;
    EXPECT_NE(r.message.find("point 4"), std::string::npos) << r.message;
    EXPECT_FALSE(fs::exists(path(f))) << f;
  }
  pts = randomPoints(10, 1);
  CloudSaveOptions opt;
  for (double res : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    opt.octomap_resolution = res;
    EXPECT_EQ(saveCloud(path("a.bt"), pts, opt).status, Status::kInvalidInput) << res;
  }
  opt.octomap_resolution = 0.01;  // addressable range is +-327.68 m
  EXPECT_EQ(saveCloud(path("a.ot"), {Vec3(500, 0, 0)}, opt).status, Status::kInvalidInput);
  // Unwritable destinations.
  for (const char* f : {"missing_dir/a.pcd", "missing_dir/a.ply", "missing_dir/a.bt"}) {
    auto r = saveCloud(path(f), pts);
    EXPECT_EQ(r.status, Status::kIoError) << f;
    EXPECT_EQ(r.message.find('\n'), std::string::npos);
  }
  fs::create_directories(path("isdir.pcd"));
  EXPECT_EQ(saveCloud(path("isdir.pcd"), pts).status, Status::kIoError);
}

// --- real maps ---------------------------------------------------------------------------

namespace {
// <shared>/realmaps/ ($QUADPLAN_SHARED_DIR, the one variable; see test_util.h).
const std::string kRealMaps = testing_util::sharedDir() + "realmaps/";
}  // namespace

TEST(CloudIoRealMaps, BinaryPcdCountsMatchReadme) {
  QP_REQUIRE_REAL_MAPS(fs::is_directory(kRealMaps), kRealMaps);
  const std::vector<std::pair<const char*, int64_t>> files = {
      {"forest_tls_lonestar_pdal.pcd", 255864},       {"forest_als_bcts1_lasR.pcd", 336912},
      {"urban_als_ahn_2386_9702.pcd", 43536},         {"street_pandar64_pjlab.pcd", 94816},
      {"indoor_corridor_octomap_geb079.pcd", 185673}, {"indoor_room_pcl_room_scan1.pcd", 112586}};
  for (const auto& [file, count] : files) {
    CloudLoadStats st;
    auto r = loadCloud(kRealMaps + file, &st);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(st.points_read, count) << file;
    EXPECT_EQ(st.non_finite_dropped, 0) << file;
    EXPECT_EQ(static_cast<int64_t>(r.value.size()), count) << file;
  }
}

TEST(CloudIoRealMaps, CompressedPcdEqualsUncompressedTwin) {
  QP_REQUIRE_REAL_MAPS(fs::is_directory(kRealMaps), kRealMaps);
  for (const char* stem : {"street_pandar64_pjlab", "indoor_room_pcl_room_scan1"}) {
    auto plain = loadCloud(kRealMaps + stem + ".pcd");
    auto comp = loadCloud(kRealMaps + stem + ".compressed.pcd");
    ASSERT_TRUE(plain.ok()) << plain.message;
    ASSERT_TRUE(comp.ok()) << comp.message;
    ASSERT_EQ(plain.value.size(), comp.value.size()) << stem;
    EXPECT_TRUE(plain.value == comp.value) << stem;
  }
}

TEST(CloudIoRealMaps, OctomapBtMatchesItsVoxelCentreTwin) {
  QP_REQUIRE_REAL_MAPS(fs::is_directory(kRealMaps), kRealMaps);
  auto bt = loadCloud(kRealMaps + "indoor_corridor_octomap_geb079.bt");
  ASSERT_TRUE(bt.ok()) << bt.message;
  auto pcd = loadCloud(kRealMaps + "indoor_corridor_octomap_geb079.pcd");
  ASSERT_TRUE(pcd.ok()) << pcd.message;
  // README: 185,673 occupied voxels of 0.08 m, extent about 39 x 15 x 3 m.
  EXPECT_EQ(bt.value.size(), 185673u);
  Vec3 lo = bt.value[0], hi = bt.value[0];
  for (const Vec3& p : bt.value) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 ext = hi - lo;
  EXPECT_NEAR(ext.x(), 39.0, 1.5);
  EXPECT_NEAR(ext.y(), 15.0, 1.5);
  EXPECT_NEAR(ext.z(), 3.0, 1.0);
  // Same voxels as the .pcd of occupied centres.
  const double res = 0.08;
  VoxelSet a, b;
  for (const Vec3& p : bt.value) a.insert(voxelOf(p, res));
  for (const Vec3& p : pcd.value) b.insert(voxelOf(p, res));
  EXPECT_EQ(a.size(), bt.value.size());
  EXPECT_TRUE(a == b);
}

// --- bad input ---------------------------------------------------------------------------

namespace {
struct BadCase {
  const char* ext;
  CloudSaveOptions opt;
};
std::vector<BadCase> allVariants() {
  std::vector<BadCase> v;
  CloudSaveOptions o;
  v.push_back({"pcd", o});
  o.ascii = true;
  v.push_back({"pcd", o});
  v.push_back({"ply", o});
  o.ascii = false;
  o.pcd_compressed = true;
  v.push_back({"pcd", o});
  o.pcd_compressed = false;
  v.push_back({"ply", o});
  v.push_back({"bt", o});
  v.push_back({"ot", o});
  v.push_back({"bin", o});
  v.push_back({"xyz", o});
  return v;
}
std::string variantName(const BadCase& c) {
  return std::string(c.ext) + (c.opt.ascii ? "/ascii" : c.opt.pcd_compressed ? "/compressed" : "");
}
}  // namespace

TEST_F(CloudIo, ZeroByteFilesFail) {
  for (const char* ext : {"pcd", "ply", "bt", "ot", "bin", "xyz"}) {
    const std::string p = path(std::string("zero.") + ext);
    writeBytes(p, "");
    auto r = loadCloud(p);
    expectFailure(r, Status::kIoError, p);
    EXPECT_NE(r.message.find("empty file"), std::string::npos) << r.message;
  }
}

TEST_F(CloudIo, TruncatedFilesFail) {
  for (const BadCase& c : allVariants()) {
    const std::string full = path(std::string("full.") + c.ext);
    const std::string cut = path(std::string("cut.") + c.ext);
    // 1001 points: odd, so half a KITTI file is not a whole number of 16-byte records, and
    // enough that half a PCL-written binary PCD (PCL pads those by 4 KiB of zeros) lacks data.
    ASSERT_TRUE(saveCloud(full, randomPoints(1001, 5, 4.0), c.opt).ok()) << variantName(c);
    const std::string bytes = readBytes(full);
    std::string half = bytes.substr(0, bytes.size() / 2);
    if (std::string(c.ext) == "xyz") {
      // A text file cut at a line end is a valid shorter file; cut inside a line instead.
      half = bytes.substr(0, bytes.find('\n', bytes.size() / 2) + 3);
    }
    writeBytes(cut, half);
    auto r = loadCloud(cut);
    expectFailure(r, Status::kIoError, cut);
  }
}

TEST_F(CloudIo, GarbageFails) {
  for (const char* ext : {"pcd", "ply", "bt", "ot", "xyz", "bin"}) {
    const std::string p = path(std::string("garbage.") + ext);
    // 4099 bytes: for headerless KITTI only the size can be checked (a multiple of 16 would
    // decode as garbage points, documented in cloud_io.h).
    writeBytes(p, garbage(4099, 99));
    expectFailure(loadCloud(p), Status::kIoError, p);
  }
}

TEST_F(CloudIo, WrongHeadersFail) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no_z.pcd",
       "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2\n"},
      {"int_x.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE I F F\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2 3\n"},
      {"size_mismatch.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\n"
       "POINTS 1\nDATA ascii\n1 2 3\n"},
      {"wh_mismatch.pcd",
       pcdHeader(3, "ascii").replace(pcdHeader(3, "ascii").find("WIDTH 3"), 7, "WIDTH 2") +
           "1 2 3\n4 5 6\n7 8 9\n"},
      {"bad_data.pcd", pcdHeader(1, "binary_lzma") + "xxxxxxxxxxxx"},
      // A second FIELDS line longer than SIZE/TYPE (fuzzer-found read past the sizes).
      {"fields_longer_than_size.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nFIELDS x y z w u v\nCOUNT 1 1 1\n"
       "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"no_data.pcd", std::string(kPcdXyzHeader) + "WIDTH 1\nHEIGHT 1\nPOINTS 1\n"},
      {"ply_as.pcd", "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n"},
      {"bad_format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n"},
      {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"},
      {"no_x.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\n"
       "end_header\n1 2\n"},
      {"no_vertex.ply",
       "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int v\n"
       "end_header\n"},
      {"pcd_as.ply", pcdHeader(0, "ascii")},
      {"ot_as.bt", "# Octomap OcTree file\nid OcTree\nsize 0\nres 0.1\ndata\n"},
      {"bad_res.bt", "# Octomap OcTree binary file\nid OcTree\nsize 0\nres -0.1\ndata\n"},
      {"no_id.bt", "# Octomap OcTree binary file\nsize 0\nres 0.1\ndata\n"},
      {"no_data.bt", "# Octomap OcTree binary file\nid OcTree\nsize 3\nres 0.1\n"},
      {"bt_as.ot", "# Octomap OcTree binary file\nid OcTree\nsize 0\nres 0.1\ndata\n"},
      {"counting.ot",
       "# Octomap OcTree file\nid CountingOcTree\nsize 1\nres 0.1\ndata\n"
       "\x01\x00\x00\x00\x00"},
      {"header_not_first.xyz", "1 2 3\nx y z\n"},
      {"short_line.csv", "1,2,3\n4,5\n"},
  };
  for (const auto& [file, content] : cases) {
    const std::string p = path(file);
    writeBytes(p, content);
    expectFailure(loadCloud(p), Status::kIoError, p);
  }
  auto r = loadCloud(path("short_line.csv"));
  EXPECT_NE(r.message.find("line 2"), std::string::npos) << r.message;
}

TEST_F(CloudIo, UnreadablePathsFail) {
  for (const char* ext : {"pcd", "ply", "bt", "ot", "bin", "xyz"}) {
    const std::string missing = path(std::string("missing.") + ext);
    auto r = loadCloud(missing);
    expectFailure(r, Status::kIoError, missing);
    EXPECT_NE(r.message.find("no such file"), std::string::npos) << r.message;
    const std::string d = path(std::string("dir.") + ext);
    fs::create_directories(d);
    r = loadCloud(d);
    expectFailure(r, Status::kIoError, d);
    EXPECT_NE(r.message.find("directory"), std::string::npos) << r.message;
  }
  const std::string unknown = path("cloud.las");
  writeBytes(unknown, "1 2 3\n");
  expectFailure(loadCloud(unknown), Status::kInvalidInput, unknown);
  expectFailure(loadCloud(path("noext")), Status::kInvalidInput, path("noext"));
}

// Every prefix of a small valid binary file must fail cleanly (never crash); random byte
// corruption must give success or a clean failure.
TEST_F(CloudIo, EveryPrefixAndRandomCorruptionIsHandled) {
  Rng rng(2024);
  for (const BadCase& c : allVariants()) {
    const std::string full = path(std::string("small.") + c.ext);
    ASSERT_TRUE(saveCloud(full, randomPoints(9, 17, 2.0), c.opt).ok());
    const std::string bytes = readBytes(full);
    // Binary formats with a header: any prefix missing real content must fail. (PCL pads
    // binary PCDs with up to 4 KiB of zeros, which a prefix may lose without harm.)
    const bool binary = !c.opt.ascii && std::string(c.ext) != "xyz" && std::string(c.ext) != "bin";
    const size_t content = bytes.find_last_not_of('\0') + 1;
    // A fresh file per case: truncating and rewriting one file costs ~1 ms per open on ext4.
    int serial = 0;
    auto fresh = [&] { return path("mut" + std::to_string(serial++) + "." + c.ext); };
    // Every cut inside the headers (< 200 bytes here), then evenly spaced cuts through the body
    // and the cuts next to its end (file writes are the cost of this test).
    std::set<size_t> cuts;
    const size_t end = std::min(bytes.size(), content + 16);
    for (size_t len = 1; len < std::min<size_t>(end, 200); ++len) cuts.insert(len);
    for (size_t k = 0; k < 96; ++k) cuts.insert(200 + k * (end - std::min<size_t>(end, 200)) / 96);
    for (size_t len : {content - 1, content, content + 1}) cuts.insert(len);
    for (size_t len : cuts) {
      if (len == 0 || len >= bytes.size()) continue;
      const std::string p = fresh();
      writeBytes(p, bytes.substr(0, len));
      auto r = loadCloud(p);
      if (binary && len < content) {
        EXPECT_FALSE(r.ok()) << variantName(c) << " prefix " << len;
      }
      if (r.ok()) {
        EXPECT_LE(r.value.size(), 9u);
      } else {
        EXPECT_EQ(r.status, Status::kIoError) << r.message;
      }
    }
    for (int trial = 0; trial < 200; ++trial) {
      std::string m = bytes;
      const int flips = static_cast<int>(rng.integer(1, 4));
      for (int f = 0; f < flips; ++f) {
        m[rng.integer(0, static_cast<int64_t>(m.size()) - 1)] =
            static_cast<char>(rng.integer(0, 255));
      }
      const std::string p = fresh();
      writeBytes(p, m);
      auto r = loadCloud(p);
      if (r.ok()) {
        for (const Vec3& q : r.value) ASSERT_TRUE(q.allFinite());
      } else {
        EXPECT_TRUE(r.status == Status::kIoError || r.status == Status::kInvalidInput) << r.message;
        EXPECT_EQ(r.message.find('\n'), std::string::npos);
      }
    }
  }
}

TEST_F(CloudIo, PcdBodyChecksAgainstHeader) {
  const std::string body12 = f32(1) + f32(2) + f32(3);
  struct Case {
    const char* file;
    std::string content;
  };
  std::string comp = pcdHeader(100, "binary_compressed");
  // Declared compressed size larger than the file.
  const std::string big_csize =
      comp + std::string("\xff\xff\x00\x00", 4) + std::string("\xb0\x04\x00\x00", 4) + "abc";
  // Uncompressed size that does not match POINTS x 12.
  const std::string bad_usize =
      comp + std::string("\x03\x00\x00\x00", 4) + std::string("\x10\x00\x00\x00", 4) + "abc";
  // Right sizes, corrupt LZF stream.
  const std::string bad_lzf = comp + std::string("\x04\x00\x00\x00", 4) +
                              std::string("\xb0\x04\x00\x00", 4) + "\xff\xff\xff\xff";
  const std::vector<Case> cases = {
      {"huge_points.pcd", pcdHeader(999999999, "binary") + body12},
      {"ascii_short.pcd", pcdHeader(3, "ascii") + "1 2 3\n4 5 6\n"},
      {"ascii_long.pcd", pcdHeader(1, "ascii") + "1 2 3\n4 5 6\n"},
      {"ascii_token.pcd", pcdHeader(2, "ascii") + "1 2 3\n4 abc 6\n"},
      {"ascii_cols.pcd", pcdHeader(2, "ascii") + "1 2 3\n4 5\n"},
      {"big_csize.pcd", big_csize},
      {"bad_usize.pcd", bad_usize},
      {"bad_lzf.pcd", bad_lzf},
      {"comp_no_sizes.pcd", comp + "ab"},
  };
  for (const Case& c : cases) {
    const std::string p = path(c.file);
    writeBytes(p, c.content);
    expectFailure(loadCloud(p), Status::kIoError, p);
  }
  auto r = loadCloud(path("ascii_token.pcd"));
  EXPECT_NE(r.message.find("abc"), std::string::npos) << r.message;
}

// --- non-finite points and valid edge cases -------------------------------------------------

TEST_F(CloudIo, NonFinitePointsAreDroppedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::string ascii_body = "1 2 3\nnan 2 3\n4 5 6\n7 inf 9\n-inf 1 1\n";
  std::string bin;
  for (float v : {1.f, 2.f, 3.f, nan, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f, inf, 9.f, -inf, 1.f, 1.f})
    bin += f32(v);
  std::string kitti;
  for (int i = 0; i < 5; ++i) kitti += bin.substr(12 * i, 12) + f32(0.5f);
  const std::string ply_bin =
      std::string("ply\nformat binary_little_endian 1.0\nelement vertex 5\n") +
      "property float x\nproperty float y\nproperty float z\nend_header\n" + bin;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"a.xyz", ascii_body},
      {"a.bin", kitti},
      {"a_ascii.pcd", pcdHeader(5, "ascii") + ascii_body},
      {"a_bin.pcd", pcdHeader(5, "binary") + bin},
      {"a.ply", ply_bin},
      {"a_ascii.ply",
       "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n" +
           ascii_body},
  };
  for (const auto& [file, content] : files) {
    const std::string p = path(file);
    writeBytes(p, content);
    WarnCapture warn;
    CloudLoadStats st;
    auto r = loadCloud(p, &st);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(st.points_read, 5) << file;
    EXPECT_EQ(st.non_finite_dropped, 3) << file;
    EXPECT_EQ(r.stats.at("points_read"), 5.0);
    EXPECT_EQ(r.stats.at("non_finite_dropped"), 3.0);
    ASSERT_EQ(r.value.size(), 2u) << file;
    EXPECT_EQ(r.value[0], Vec3(1, 2, 3));
    EXPECT_EQ(r.value[1], Vec3(4, 5, 6));
    ASSERT_EQ(warn.lines.size(), 1u) << file;
    EXPECT_NE(warn.lines[0].find("dropped 3 of 5"), std::string::npos) << warn.lines[0];
    EXPECT_NE(warn.lines[0].find(p), std::string::npos);
  }
}

TEST_F(CloudIo, EmptyButValidFilesGiveNoPoints) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {"e_ascii.pcd", pcdHeader(0, "ascii")},
      {"e_bin.pcd", pcdHeader(0, "binary")},
      {"e_comp.pcd", pcdHeader(0, "binary_compressed")},
      {"e.ply",
       "ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty double x\n"
       "property double y\nproperty double z\nend_header\n"},
      {"e.xyz", "# nothing here\n\n   \n# still nothing\n"},
      {"e.bt", "# Octomap OcTree binary file\nid OcTree\nsize 0\nres 0.05\ndata\n"},
      {"e.ot", "# Octomap OcTree file\nid OcTree\nsize 0\nres 0.05\ndata\n"},
  };
  for (const auto& [file, content] : files) {
    const std::string p = path(file);
    writeBytes(p, content);
    WarnCapture warn;
    CloudLoadStats st;
    auto r = loadCloud(p, &st);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_TRUE(r.value.empty()) << file;
    EXPECT_EQ(st.points_read, 0);
    EXPECT_TRUE(warn.lines.empty()) << file;
  }
}

TEST_F(CloudIo, PcdDoubleAndExtraFieldsOrganized) {
  // x y z as float64 between an int intensity, a packed rgb and a 3-count normal; 2 x 2 grid.
  std::string h =
      "VERSION 0.7\nFIELDS intensity x y z rgb normal\nSIZE 2 8 8 8 4 4\nTYPE U F F F F F\n"
      "COUNT 1 1 1 1 1 3\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n";
  std::string body;
  std::vector<Vec3> expected;
  for (int i = 0; i < 4; ++i) {
    const Vec3 p(0.1 * i, -1e-3 * i, 1234.5678901234 + i);
    expected.push_back(p);
    body += std::string("\x07\x00", 2) + f64(p.x()) + f64(p.y()) + f64(p.z()) + f32(0.f) +
            f32(0.f) + f32(1.f) + f32(0.f);
  }
  writeBytes(path("d.pcd"), h + body);
  auto r = loadCloud(path("d.pcd"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value, expected);  // doubles kept exactly

  // The same as ascii, with comments and CRLF line ends.
  std::string a = "# comment\r\n" + h;
  a.replace(a.find("DATA binary"), 11, "DATA ascii");
  std::ostringstream os;
  os.precision(17);
  for (const Vec3& p : expected)
    os << "7 " << p.x() << ' ' << p.y() << ' ' << p.z() << " 0 0 1 0\r\n";
  writeBytes(path("d_ascii.pcd"), a + os.str());
  r = loadCloud(path("d_ascii.pcd"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value, expected);
}

TEST_F(CloudIo, PlySkipsOtherPropertiesAndElements) {
  // Big-endian, a list element before the vertices, doubles mixed with other types, faces after.
  std::string h =
      "ply\nformat binary_big_endian 1.0\ncomment test\nobj_info x\nelement camera 2\n"
      "property list uchar float params\nproperty short id\nelement vertex 3\nproperty uchar red\n"
      "property double z\nproperty float x\nproperty int flags\nproperty float y\n"
      "element face 2\nproperty list uint int vertex_indices\nend_header\n";
  auto be = [](std::string s) {
    std::reverse(s.begin(), s.end());
    return s;
  };
  std::string b;
  b += std::string("\x02", 1) + f32be(1) + f32be(2) + std::string("\x00\x05", 2);  // camera 0
  b += std::string("\x00", 1) + std::string("\x00\x06", 2);                        // camera 1
  const std::vector<Vec3> expected = {Vec3(1.5, -2.25, 0.125), Vec3(3, 4, 5), Vec3(-7, 8, 1e-3)};
  for (const Vec3& p : expected) {
    b += std::string("\xff", 1) + be(f64(p.z())) + f32be(static_cast<float>(p.x())) +
         std::string("\x00\x00\x00\x01", 4) + f32be(static_cast<float>(p.y()));
  }
  b += std::string("\x00\x00\x00\x03", 4) + std::string(12, '\0');  // face 0
  b += std::string("\x00\x00\x00\x01", 4) + std::string(4, '\0');   // face 1
  writeBytes(path("mixed.ply"), h + b);
  auto r = loadCloud(path("mixed.ply"));
  ASSERT_TRUE(r.ok()) << r.message;
  std::vector<Vec3> want = roundedToFloat(expected);
  for (size_t i = 0; i < want.size(); ++i) want[i].z() = expected[i].z();  // z stored as double
  EXPECT_EQ(r.value, want);

  // Cutting the trailing face list is detected although the vertices are complete.
  writeBytes(path("mixed_cut.ply"), h + b.substr(0, b.size() - 2));
  expectFailure(loadCloud(path("mixed_cut.ply")), Status::kIoError, path("mixed_cut.ply"));

  // Ascii with faces and an extra property.
  const std::string a =
      "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nproperty uchar red\r\nelement face 1\r\nproperty list uchar int vi\r\n"
      "end_header\r\n1 2 3 255\r\n4 5 6 0\r\n3 0 1 0\r\n";
  writeBytes(path("faces.ply"), a);
  r = loadCloud(path("faces.ply"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value, (std::vector<Vec3>{Vec3(1, 2, 3), Vec3(4, 5, 6)}));
  writeBytes(path("faces_cut.ply"), a.substr(0, a.size() - 5));
  expectFailure(loadCloud(path("faces_cut.ply")), Status::kIoError, path("faces_cut.ply"));
  // A vertex count far beyond the file is a clean truncation error, not an allocation.
  std::string huge = h;
  huge.replace(huge.find("vertex 3"), 8, "vertex 4000000000");
  writeBytes(path("huge.ply"), huge + b);
  expectFailure(loadCloud(path("huge.ply")), Status::kIoError, path("huge.ply"));
}

TEST_F(CloudIo, XyzSeparatorsCommentsAndExtraColumns) {
  const std::string text =
      "\xEF\xBB\xBF# exported\r\n1,2,3\r\n\r\n  # indented comment\n4 5 6 0.5 label\n"
      "+7\t-8 , 9e-1\n1e3,2.5,-0\n";
  writeBytes(path("p.txt"), text);
  auto r = loadCloud(path("p.txt"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value, (std::vector<Vec3>{Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(7, -8, 0.9),
                                        Vec3(1000, 2.5, 0)}));
  writeBytes(path("bad.xyz"), "1 2 3\n# ok\n4 five 6\n");
  r = loadCloud(path("bad.xyz"));
  expectFailure(r, Status::kIoError, path("bad.xyz"));
  EXPECT_NE(r.message.find("line 3"), std::string::npos) << r.message;
}

// --- issue 10 item 12: messages and tolerated oddities ---------------------------------------

TEST_F(CloudIo, XyzNumberBeyondTheDoubleRangeIsNotFinite) {
  writeBytes(path("big.xyz"), "1 2 3\n1e309 0 0\n4 5 6\n-1e309,1,1\n1e-400 7 8\n");
  WarnCapture warn;
  CloudLoadStats st;
  auto r = loadCloud(path("big.xyz"), &st);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(st.points_read, 5);
  EXPECT_EQ(st.non_finite_dropped, 2);
  EXPECT_EQ(r.value, (std::vector<Vec3>{Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(0, 7, 8)}));
  std::string all;
  for (const std::string& l : warn.lines) all += l + "\n";
  EXPECT_NE(all.find("line 2: a coordinate beyond the double range is not finite"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("line 5: a coordinate below the double range was read as 0"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("dropped 2 of 5"), std::string::npos) << all;
  EXPECT_EQ(all.find("fewer than 3 numbers"), std::string::npos) << all;
}

TEST_F(CloudIo, CsvHeaderRowIsAccepted) {
  writeBytes(path("h.csv"), "x,y,z,intensity\r\n1,2,3,0.5\n4,5,6,1\n");
  auto r = loadCloud(path("h.csv"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value, (std::vector<Vec3>{Vec3(1, 2, 3), Vec3(4, 5, 6)}));
  writeBytes(path("h.xyz"), "# comment first\nX Y Z\n1 2 3\n");
  r = loadCloud(path("h.xyz"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value.size(), 1u);
  // Only the first content line may be a header, and only when no token of it is a number.
  for (const char* bad : {"x,y,z\nx,y,z\n1,2,3\n", "x,2,3\n1,2,3\n", "1,2,3\nx,y,z\n"}) {
    writeBytes(path("bad.csv"), bad);
    expectFailure(loadCloud(path("bad.csv")), Status::kIoError, path("bad.csv"));
  }
}

TEST_F(CloudIo, PcdTrailingBytesAndUnknownVersionWarn) {
  const std::string body = f32(1) + f32(2) + f32(3) + f32(4) + f32(5) + f32(6);
  std::string v9 = pcdHeader(2, "binary");
  v9.replace(v9.find("VERSION 0.7"), 11, "VERSION 9.1");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"trail.pcd", pcdHeader(2, "binary") + body + "JUNK"},
      {"v9.pcd", v9 + body},
  };
  for (const auto& [file, content] : files) {
    writeBytes(path(file), content);
    WarnCapture warn;
    CloudLoadStats st;
    auto r = loadCloud(path(file), &st);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.value, (std::vector<Vec3>{Vec3(1, 2, 3), Vec3(4, 5, 6)})) << file;
    EXPECT_EQ(st.warnings, 1) << file;
    ASSERT_EQ(warn.lines.size(), 1u) << file;
    EXPECT_NE(warn.lines[0].find(path(file)), std::string::npos) << warn.lines[0];
    EXPECT_NE(warn.lines[0].find(file == "v9.pcd" ? "unknown VERSION '9.1'" : "4 trailing bytes"),
              std::string::npos)
        << warn.lines[0];
  }
  // A clean file warns about nothing.
  ASSERT_TRUE(saveCloud(path("clean.pcd"), {Vec3(1, 2, 3)}).ok());
  WarnCapture warn;
  ASSERT_TRUE(loadCloud(path("clean.pcd")).ok());
  EXPECT_TRUE(warn.lines.empty());
}

// Fuzzer-found: PCL's readHeader went on parsing body lines that start with a header keyword,
// and "POINTS 9999999999999999" made it allocate 10^16 points before any check. The body here
// is exactly two points whose 24 bytes read as that line.
TEST_F(CloudIo, PcdBodyLinesAreNotParsedAsHeader) {
  const std::string body = "POINTS 9999999999999999\n";
  ASSERT_EQ(body.size(), 24u);
  writeBytes(path("kw.pcd"), pcdHeader(2, "binary") + body);
  WarnCapture quiet;
  auto r = loadCloud(path("kw.pcd"));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value.size(), 2u);
}

// --- issue 10 item 6: atomic output -----------------------------------------------------------

TEST_F(CloudIo, SaveReplacesTheFileAtomically) {
  for (const char* ext : {"pcd", "ply", "bt", "bin", "xyz"}) {
    const std::string p = path(std::string("out.") + ext);
    const std::string link = path(std::string("link.") + ext);
    writeBytes(p, "previous content");
    fs::create_hard_link(p, link);
    ASSERT_TRUE(saveCloud(p, {Vec3(1, 2, 3)}).ok()) << ext;
    // Written to a new inode and renamed: the old inode (the hard link) is untouched, which an
    // in-place truncate-and-write would not do.
    EXPECT_EQ(readBytes(link), "previous content") << ext;
    EXPECT_FALSE(sameFile(p, link)) << ext;
    auto r = loadCloud(p);
    ASSERT_TRUE(r.ok()) << r.message;
  }
  // No temporary file is left next to the outputs.
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST_F(CloudIo, FailedAtomicWriteKeepsThePreviousFile) {
  const std::string p = path("keep.json");
  writeBytes(p, "old");
  const std::string err = writeAtomically(p, [&](const std::string& tmp) {
    std::ofstream(tmp) << "half a fi";
    EXPECT_EQ(readBytes(p), "old");  // the final name is never written directly
    EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(p).parent_path());
    return std::string("simulated failure");
  });
  EXPECT_EQ(err, "simulated failure");
  EXPECT_EQ(readBytes(p), "old");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // the temporary file was removed
  EXPECT_EQ(writeFileAtomic(p, "new"), "");
  EXPECT_EQ(readBytes(p), "new");
  fs::create_directories(path("d.pcd"));
  EXPECT_NE(writeFileAtomic(path("d.pcd"), "x").find("directory"), std::string::npos);
}

TEST_F(CloudIo, SameFileSeesThroughSpellingsAndLinks) {
  const std::string a = path("a.pcd");
  writeBytes(a, "x");
  fs::create_hard_link(a, path("hard.pcd"));
  fs::create_symlink(a, path("sym.pcd"));
  EXPECT_TRUE(sameFile(a, a));
  EXPECT_TRUE(sameFile(a, (dir_ / "." / "a.pcd").string()));
  EXPECT_TRUE(sameFile(a, path("hard.pcd")));
  EXPECT_TRUE(sameFile(a, path("sym.pcd")));
  writeBytes(path("b.pcd"), "x");
  EXPECT_FALSE(sameFile(a, path("b.pcd")));
  EXPECT_FALSE(sameFile(a, path("missing.pcd")));
}

// --- fuzzing: the seed corpus and every input a fuzzer ever crashed on ------------------------

// test/data/fuzz/<loader>/ (seeds: valid files) and test/data/fuzz_crashes/<loader>/ (inputs
// that once crashed a loader, kept as regression tests; libFuzzer names them without an
// extension, so each is replayed under its loader's extension).
TEST_F(CloudIo, FuzzCorpusAndCrashesReplayCleanly) {
  int seeds = 0, crashes = 0;
  for (const char* sub : {"fuzz", "fuzz_crashes"}) {
    const fs::path root = fs::path(QP_SOURCE_DIR) / "test" / "data" / sub;
    if (!fs::is_directory(root)) continue;
    for (const auto& loader : fs::directory_iterator(root)) {
      if (!loader.is_directory()) continue;
      const std::string ext = loader.path().filename().string();
      CloudFormat fmt;
      ASSERT_TRUE(cloudFormatFromPath("x." + ext, &fmt)) << loader.path();
      for (const auto& f : fs::directory_iterator(loader.path())) {
        if (!f.is_regular_file() || f.path().filename().string()[0] == '.') continue;
        const std::string p = path("replay." + ext);
        writeBytes(p, readBytes(f.path().string()));
        WarnCapture quiet;
        CloudLoadStats st;
        auto r = loadCloud(p, &st);
        if (std::string(sub) == "fuzz") {
          ++seeds;
          ASSERT_TRUE(r.ok()) << f.path() << ": " << r.message;  // seeds are valid files
          EXPECT_EQ(r.value.size(), 4u) << f.path();
        } else {
          ++crashes;
          if (r.ok()) {
            for (const Vec3& q : r.value) EXPECT_TRUE(q.allFinite()) << f.path();
          } else {
            EXPECT_EQ(r.message.find('\n'), std::string::npos) << f.path();
          }
        }
      }
    }
  }
  EXPECT_GE(seeds, 9);  // every writer variant has a seed (test/fuzz/make_seeds.cpp)
  (void)crashes;
}
