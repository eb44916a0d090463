#include "quadplan/corridor/corridor_generator.h"

namespace quadplan {
Registry<CorridorGenerator>& corridorRegistry() {
  static Registry<CorridorGenerator> registry;
  return registry;
}
}  // namespace quadplan
