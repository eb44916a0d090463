// Benchmark: in-process 10 s flights (simulator at 1 kHz + tracker), median wall time and
// real-time factor. Target (issue 5): <= 0.1 s wall per 10 s flight (>= 100x real time).
//   build/devel/lib/quadplan/bench_sim [repetitions]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "quadplan/control/reference.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/eval/flight.h"
#include "quadplan/sim/simulator.h"

using namespace quadplan;

namespace {

// Figure-eight with a 10 s period and 3 m/s peak speed, as quintic Hermite pieces of 0.1 s.
Trajectory figureEight10s() {
  const double a = 4.0, b = 2.0, z0 = 2.0, T = 10.0, w = 2.0 * M_PI / T;
  std::vector<State> states;
  for (int i = 0; i <= 100; ++i) {
    const double t = T * i / 100;
    State s;
    s.t = t;
    s.pos = Vec3(a * std::sin(w * t), b * std::sin(2 * w * t), z0);
    s.vel = Vec3(a * w * std::cos(w * t), 2 * b * w * std::cos(2 * w * t), 0);
    s.acc = Vec3(-a * w * w * std::sin(w * t), -4 * b * w * w * std::sin(2 * w * t), 0);
    states.push_back(s);
  }
  return quinticHermite(states).value;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double medianWall(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    Stopwatch w;
    f();
    t.push_back(w.seconds());
  }
  return median(t);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 11;
  const Trajectory traj = figureEight10s();
  const VehicleModel vp;
  const TrackerParams tp;
  FlightOptions fo;
  fo.hover_after = 0.0;  // exactly 10 s simulated

  // A 20 x 10 x 5 m map at 0.1 m with pillars away from the path, for the collision check.
  GridSpec spec;
  auto grid = VoxelGrid::create(spec);
  for (int i = 0; i < 200; i += 10)
    for (int k = 0; k < 50; ++k) grid.value.setOccupied(Vec3i(i, 5, k));

  FlightResult last;
  std::printf("bench_sim: %d repetitions, 10 s figure-eight (3 m/s peak), sim 1 kHz RK4\n", reps);
  struct Case {
    const char* name;
    double control_rate;
    const VoxelGrid* map;
  };
  for (const Case& c : {Case{"control 500 Hz, no map", 500.0, nullptr},
                        Case{"control 500 Hz, map check", 500.0, &grid.value},
                        Case{"control 1 kHz, map check", 1000.0, &grid.value}}) {
    FlightOptions o = fo;
    o.control_rate = c.control_rate;
    const double wall = medianWall(reps, [&] {
      auto r = flyTrajectory(traj, c.map, vp, tp, o);
      last = r.value;
    });
    std::printf("  %-28s median wall %.4f s  real-time factor %6.0fx  (mean error %.4f m, %s)\n",
                c.name, wall, 10.0 / wall, last.tracking_error_mean,
                last.crashed ? "crashed" : "no crash");
  }
  // The simulator alone (no controller): 10 000 RK4 steps.
  const double wall = medianWall(reps, [&] {
    Simulator sim(vp, SimParams());
    SimState s;
    s.rpm = Vec4::Constant(vp.hoverRpm());
    sim.setState(s);
    sim.setCommand(s.rpm, true);
    for (int k = 0; k < 10000; ++k) sim.step();
  });
  std::printf("  %-28s median wall %.4f s  real-time factor %6.0fx  (%.0f ns / RK4 step)\n",
              "simulator only", wall, 10.0 / wall, wall / 10000 * 1e9);
  return 0;
}
