#include "features_command.h"

namespace vloc::apps {

void RegisterFeaturesBenchCommand(CLI::App& features_group, CommandTable& table) {
  (void)features_group;
  (void)table;
}

}  // namespace vloc::apps
