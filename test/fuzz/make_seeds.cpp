// Writes the fuzz seed corpus: a few points in every variant each writer supports, into
// <out>/<loader>/ (the committed copy is test/data/fuzz/). Run: make_fuzz_seeds test/data/fuzz
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "quadplan/map/cloud_io.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path out = argv[1];
  const std::vector<quadplan::Vec3> pts = {
      {0.05, 0.05, 0.05}, {1.0, -2.5, 0.75}, {-3.25, 4.0, 2.0}, {0.35, 0.35, 0.15}};
  struct Seed {
    const char* loader;
    const char* name;
    quadplan::CloudSaveOptions opt;
  };
  quadplan::CloudSaveOptions ascii, compressed;
  ascii.ascii = true;
  compressed.pcd_compressed = true;
  const Seed seeds[] = {
      {"pcd", "binary.pcd", {}},     {"pcd", "ascii.pcd", ascii},
      {"pcd", "compressed.pcd", compressed}, {"ply", "binary.ply", {}},
      {"ply", "ascii.ply", ascii},   {"bt", "tree.bt", {}},
      {"ot", "tree.ot", {}},         {"bin", "scan.bin", {}},
      {"xyz", "points.xyz", {}},
  };
  for (const Seed& s : seeds) {
    fs::create_directories(out / s.loader);
    auto r = quadplan::saveCloud((out / s.loader / s.name).string(), pts, s.opt);
    if (!r.ok()) {
      std::fprintf(stderr, "%s\n", r.message.c_str());
      return 1;
    }
  }
  return 0;
}
