// vloc eval: see RegisterCommands below for the subcommands and their options.

#include "command_table.h"

namespace vloc::apps {

void RegisterEvalCommands(CLI::App& root, CommandTable& table) {
  (void)root;
  (void)table;
}

}  // namespace vloc::apps
