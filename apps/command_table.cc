#include "command_table.h"

#include <utility>

namespace vloc::apps {

CLI::App* CommandTable::Add(CLI::App& parent, const std::string& name,
                            const std::string& description, Action action) {
  CLI::App* command = parent.add_subcommand(name, description);
  command->final_callback([this, action = std::move(action)]() { selected_ = action; });
  commands_.push_back(command);
  return command;
}

}  // namespace vloc::apps
