#pragma once

// Subcommands of the `vloc features` group, one file each (features_*_command.cc).

#include "command_table.h"

namespace vloc::apps {

void RegisterFeaturesBenchCommand(CLI::App& features_group, CommandTable& table);
void RegisterFeaturesEvalHpatchesCommand(CLI::App& features_group, CommandTable& table);

}  // namespace vloc::apps
