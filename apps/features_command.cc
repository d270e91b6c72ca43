// vloc features: the group of feature subcommands.
//   vloc features bench          timing of the learned extractors (features_bench_command.cc)
//   vloc features eval-hpatches  repeatability and matching accuracy (features_eval_command.cc)
//   vloc features match          match two images (features_match_command.cc)

#include "features_command.h"

namespace vloc::apps {

void RegisterFeaturesCommands(CLI::App& root, CommandTable& table) {
  CLI::App* group = root.add_subcommand(
      "features", "Learned and ORB features: benchmark, evaluate on HPatches, match two images");
  group->require_subcommand(1);
  RegisterFeaturesBenchCommand(*group, table);
  RegisterFeaturesEvalHpatchesCommand(*group, table);
  RegisterFeaturesMatchCommand(*group, table);
}

}  // namespace vloc::apps
