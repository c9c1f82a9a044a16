// rockex: the command-line tool; every subcommand registers itself (command.h).
#include <algorithm>
#include <exception>
#include <iostream>

#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "util/logging.h"

namespace rockex::cli {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace rockex::cli

int main(int argc, char** argv) {
  using namespace rockex;
  CLI::App app{"rockex: autonomous rock capture with a GP model and a GP-UKF", "rockex"};
  app.require_subcommand(1);
  app.fallthrough();
  util::CommonOptions common;
  util::AddCommonOptions(app, common);

  auto& commands = cli::Registry();
  std::sort(commands.begin(), commands.end(),
            [](const cli::Command& a, const cli::Command& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, cli::RunFn>> runs;
  for (auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    runs.emplace_back(sub, c.setup(*sub, common));
  }
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("rockex", common.rig, common.log_level);
  for (auto& [sub, run] : runs) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "rockex " << sub->get_name() << ": error: " << e.what() << "\n";
        return util::ExitCodeFor(e);
      }
    }
  }
  return util::kUsageError;
}
