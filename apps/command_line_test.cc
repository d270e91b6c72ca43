// Every command's usage and bad-value paths, parsed in process as main() parses them: an unknown
// option, a missing required option, a missing value and a value of the wrong type, for every
// command in the table; the exit code and the one-line message.

#include "command_line.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace vloc::apps {
namespace {

// The command line as main() builds it.
struct CommandLine {
  CommandLine() { BuildCommandLine(root, table, flags); }
  CLI::App root;
  CommandTable table;
  GlobalFlags flags;
};

struct Outcome {
  bool parsed = false;  // no error: the command line selects an action
  bool help = false;    // --help or --version
  ParseFailure failure;
};

Outcome Parse(const std::string& command_line) {
  CommandLine cli;
  Outcome outcome;
  try {
    cli.root.parse(command_line, /*program_name_included=*/false);
    outcome.parsed = cli.table.has_selection();
  } catch (const CLI::ParseError& error) {
    outcome.help = error.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success);
    if (!outcome.help) outcome.failure = DescribeParseError(cli.root, error);
  }
  return outcome;
}

// "eval ate" for `vloc eval ate`.
std::string Arguments(const CLI::App& command) {
  std::string path = command.get_name();
  for (const CLI::App* parent = command.get_parent(); parent->get_parent() != nullptr;
       parent = parent->get_parent()) {
    path = parent->get_name() + " " + path;
  }
  return path;
}

std::vector<std::string> CommandsOfTheTable() {
  const CommandLine cli;
  std::vector<std::string> commands;
  for (const CLI::App* command : cli.table.commands()) commands.push_back(Arguments(*command));
  return commands;
}

bool IsNumeric(const CLI::Option& option) {
  static const std::set<std::string> kNumeric = {"INT", "UINT", "FLOAT", "NUMBER"};
  return kNumeric.count(option.get_type_name()) > 0;
}

void ExpectOneLine(const ParseFailure& failure, const std::string& command) {
  EXPECT_EQ(failure.message.find('\n'), std::string::npos) << failure.message;
  EXPECT_EQ(failure.message.rfind("vloc " + command + ":", 0), 0u) << failure.message;
  EXPECT_NE(failure.message.find("--help"), std::string::npos) << failure.message;
}

TEST(CommandLine, TheTableHoldsEveryCommand) {
  const std::vector<std::string> commands = CommandsOfTheTable();
  const std::set<std::string> listed(commands.begin(), commands.end());
  for (const char* command : {"dataset info", "dataset convert", "eval ate", "eval rpe",
                              "eval plot", "features bench", "features match", "synth",
                              "synth check", "odometry", "map build", "map info",
                              "map import-colmap", "localize-image", "localize",
                              "config map", "config odometry"}) {
    EXPECT_EQ(listed.count(command), 1u) << command;
  }
}

TEST(CommandLine, AnUnknownOptionIsAUsageErrorOfEveryCommand) {
  for (const std::string& command : CommandsOfTheTable()) {
    SCOPED_TRACE(command);
    const Outcome outcome = Parse(command + " --no-such-option");
    ASSERT_FALSE(outcome.parsed || outcome.help);
    EXPECT_EQ(outcome.failure.exit_code, kExitUsage);
    // Named even where a required option is missing too, which CLI11 reports first.
    EXPECT_NE(outcome.failure.message.find("unknown option or argument '--no-such-option'"),
              std::string::npos)
        << outcome.failure.message;
    ExpectOneLine(outcome.failure, command);
  }
}

TEST(CommandLine, AMissingRequiredOptionIsAUsageError) {
  int commands_with_required = 0;
  const CommandLine cli;
  for (const CLI::App* app : cli.table.commands()) {
    const std::vector<const CLI::Option*> required =
        app->get_options([](const CLI::Option* option) { return option->get_required(); });
    if (required.empty()) continue;
    ++commands_with_required;
    const std::string command = Arguments(*app);
    SCOPED_TRACE(command);
    const Outcome outcome = Parse(command);
    ASSERT_FALSE(outcome.parsed || outcome.help);
    EXPECT_EQ(outcome.failure.exit_code, kExitUsage);
    EXPECT_NE(outcome.failure.message.find("is required"), std::string::npos)
        << outcome.failure.message;
    ExpectOneLine(outcome.failure, command);
  }
  EXPECT_GE(commands_with_required, 10);
}

TEST(CommandLine, ANumberOptionGivenTextIsAnInvalidValueOfEveryCommand) {
  int numeric_options = 0;
  const CommandLine cli;
  for (const CLI::App* app : cli.table.commands()) {
    const std::string command = Arguments(*app);
    for (const CLI::Option* option : app->get_options()) {
      if (!IsNumeric(*option) || option->get_expected_min() == 0) continue;
      ++numeric_options;
      const std::string name = option->get_name(/*positional=*/false, /*all_options=*/false);
      SCOPED_TRACE(command + " " + name);
      const Outcome outcome = Parse(command + " " + name + " not-a-number");
      ASSERT_FALSE(outcome.parsed || outcome.help);
      EXPECT_EQ(outcome.failure.exit_code, kExitInvalidValue) << outcome.failure.message;
      EXPECT_NE(outcome.failure.message.find(name), std::string::npos) << outcome.failure.message;
      ExpectOneLine(outcome.failure, command);
    }
  }
  EXPECT_GE(numeric_options, 40);
}

TEST(CommandLine, AnOptionWithoutItsValueIsAUsageError) {
  const Outcome outcome = Parse("eval ate --gt");
  ASSERT_FALSE(outcome.parsed || outcome.help);
  EXPECT_EQ(outcome.failure.exit_code, kExitUsage);
  ExpectOneLine(outcome.failure, "eval ate");
}

TEST(CommandLine, AnUnknownCommandIsAUsageError) {
  Outcome outcome = Parse("no-such-command");
  EXPECT_EQ(outcome.failure.exit_code, kExitUsage);
  EXPECT_EQ(outcome.failure.message, "vloc: unknown command 'no-such-command' (see 'vloc --help')");
  outcome = Parse("map no-such-command");
  EXPECT_EQ(outcome.failure.exit_code, kExitUsage);
  EXPECT_EQ(outcome.failure.message,
            "vloc map: unknown command 'no-such-command' (see 'vloc map --help')");
  outcome = Parse("map");
  EXPECT_EQ(outcome.failure.exit_code, kExitUsage);
  EXPECT_EQ(outcome.failure.message, "vloc map: a command is required (see 'vloc map --help')");
}

TEST(CommandLine, AWholeCommandLineSelectsItsActionAndHelpIsNoError) {
  EXPECT_TRUE(Parse("eval ate --gt a.txt --est b.txt").parsed);
  EXPECT_TRUE(Parse("odometry --sequence dir --out t.txt --max-frames 5").parsed);
  EXPECT_TRUE(Parse("odometry --help").help);
  EXPECT_TRUE(Parse("--version").help);
}

}  // namespace
}  // namespace vloc::apps
