#include "quadplan/backend/backend.h"

namespace quadplan {
Registry<BackEnd>& backEndRegistry() {
  static Registry<BackEnd> registry;
  return registry;
}
}  // namespace quadplan
