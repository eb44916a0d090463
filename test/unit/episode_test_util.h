// One product episode on a generated map, as the tests of several stages run it.
#pragma once

#include <cstdint>
#include <string>

#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/mapgen/mapgen.h"
#include "test_util.h"

namespace quadplan {
namespace testing_util {

// Generator (with the product's hooks: JPS feasibility) and the planning map on the generated
// box; the generated map (start, goal, points) in *generated when given.
inline PlanningMap planningMapOfGenerated(const std::string& type, uint64_t seed,
                                          const PipelineConfig& cfg,
                                          GeneratedMap* generated = nullptr) {
  auto gm = generateMap(type, seed, MapGenParams(), nullptr, productMapGenHooks(MapGenParams()));
  requireOk(gm);
  PipelineParams pp;
  pp.grid = gm.value.box;
  auto pm = buildPlanningMap(gm.value.points, pp, cfg.vehicle.radius);
  requireOk(pm);
  if (generated) *generated = gm.value;
  return pm.value;
}

// runEpisode on that map from its start to its goal with `frontend` + `backend`, seeded by
// `seed`.
inline EpisodeResult episodeOnGeneratedMap(const std::string& type, uint64_t seed,
                                           const std::string& frontend,
                                           const std::string& backend,
                                           const PipelineConfig& cfg) {
  GeneratedMap gm;
  const PlanningMap pm = planningMapOfGenerated(type, seed, cfg, &gm);
  EpisodeRequest req;
  req.start.pos = gm.start.pos;
  req.goal.pos = gm.goal.pos;
  req.frontend = frontend;
  req.backend = backend;
  req.seed = seed;
  return runEpisode(pm, req, cfg);
}

}  // namespace testing_util
}  // namespace quadplan
