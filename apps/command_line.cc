#include "command_line.h"

#include <vector>

namespace vloc::apps {
namespace {

// The subcommand the parse reached: the last one selected at each level.
const CLI::App& DeepestSelected(const CLI::App& root) {
  const CLI::App* app = &root;
  for (std::vector<CLI::App*> selected = app->get_subcommands(); !selected.empty();
       selected = app->get_subcommands()) {
    app = selected.back();
  }
  return *app;
}

std::string CommandPath(const CLI::App& app) {
  std::string path = app.get_name();
  for (const CLI::App* parent = app.get_parent(); parent != nullptr;
       parent = parent->get_parent()) {
    path = parent->get_name() + " " + path;
  }
  return path;
}

}  // namespace

void BuildCommandLine(CLI::App& root, CommandTable& table, GlobalFlags& flags) {
  root.description(
      "vloc: long-term visual localization against a prior map, on a CPU.\n"
      "Run 'vloc <command> --help' for the options of each command.");
  root.name("vloc");
  root.require_subcommand(1);
  root.set_version_flag("--version", "vloc 0.1.0");
  root.add_flag("-v,--verbose", flags.verbose, "Print debug messages");
  root.add_flag("-q,--quiet", flags.quiet, "Print warnings and errors only");

  RegisterDatasetCommands(root, table);
  RegisterEvalCommands(root, table);
  RegisterFeaturesCommands(root, table);
  RegisterSynthCommands(root, table);
  RegisterOdometryCommands(root, table);
  RegisterMapCommands(root, table);
  RegisterLocalizeImageCommand(root, table);
  RegisterLocalizeCommand(root, table);
  RegisterConfigCommands(root, table);
}

ParseFailure DescribeParseError(const CLI::App& root, const CLI::ParseError& error) {
  const CLI::App& command = DeepestSelected(root);
  const std::string path = CommandPath(command);
  const std::string help = " (see '" + path + " --help')";
  const std::vector<std::string> extras = command.remaining();
  // A group (vloc, vloc map, ...) takes commands; a command takes options and arguments.
  const bool group = command.get_require_subcommand_min() > 0;
  if (group && extras.empty() && command.get_subcommands().empty()) {
    return {kExitUsage, path + ": a command is required" + help};
  }
  if (!extras.empty()) {
    return {kExitUsage, path + ": unknown " + (group ? "command" : "option or argument") + " '" +
                            extras.front() + "'" + help};
  }
  const bool invalid_value = dynamic_cast<const CLI::ConversionError*>(&error) != nullptr ||
                             dynamic_cast<const CLI::ValidationError*>(&error) != nullptr;
  return {invalid_value ? kExitInvalidValue : kExitUsage, path + ": " + error.what() + help};
}

}  // namespace vloc::apps
