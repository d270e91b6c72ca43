// vloc features match: registered into the `features` group (helper "orb" fills this file).

#include "command_table.h"

namespace vloc::apps {

void RegisterFeaturesMatchCommand(CLI::App& features_group, CommandTable& table) {
  (void)features_group;
  (void)table;
}

}  // namespace vloc::apps
