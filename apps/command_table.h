#pragma once

// The table of vloc subcommands. Each command file registers its subcommands with an action that
// runs after the whole command line has parsed; main() runs the selected action and turns its
// Status into one line on stderr and a documented exit code.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc::apps {

class CommandTable {
 public:
  using Action = std::function<Status()>;

  // Adds `name` under `parent`; `action` runs when it is the command given.
  CLI::App* Add(CLI::App& parent, const std::string& name, const std::string& description,
                Action action);

  bool has_selection() const { return static_cast<bool>(selected_); }
  Status RunSelected() const { return selected_(); }

  // Every command added, in the order of registration (the tests walk them all).
  const std::vector<CLI::App*>& commands() const { return commands_; }

 private:
  Action selected_;
  std::vector<CLI::App*> commands_;
};

// One registration function per command file.
void RegisterEvalCommands(CLI::App& root, CommandTable& table);
void RegisterDatasetCommands(CLI::App& root, CommandTable& table);
// `vloc features ...` (features_command.cc); it calls RegisterFeaturesMatchCommand
// (features_match_command.cc) to add `vloc features match` to the group.
void RegisterFeaturesCommands(CLI::App& root, CommandTable& table);
void RegisterFeaturesMatchCommand(CLI::App& features_group, CommandTable& table);
void RegisterSynthCommands(CLI::App& root, CommandTable& table);
void RegisterOdometryCommands(CLI::App& root, CommandTable& table);
// `vloc map build|info|export-ply|import-colmap` (map_command.cc).
void RegisterMapCommands(CLI::App& root, CommandTable& table);
// `vloc localize-image` (localize_image_command.cc).
void RegisterLocalizeImageCommand(CLI::App& root, CommandTable& table);
// `vloc localize` (localize_command.cc).
void RegisterLocalizeCommand(CLI::App& root, CommandTable& table);
// `vloc config map|odometry` (config_command.cc).
void RegisterConfigCommands(CLI::App& root, CommandTable& table);
// `vloc map eval-retrieval` (map_retrieval_command.cc), added to the map group.
void RegisterMapRetrievalCommand(CLI::App& map_group, CommandTable& table);

}  // namespace vloc::apps
