#include "cli/run_self.h"

#include <cstdio>

#include "cli/self_path.h"
#include "util/process.h"

namespace rockex::cli {

int RunSelf(const std::vector<std::string>& args, const util::CommonOptions* common, const std::string& prefix,
            const std::filesystem::path& stderr_path) {
  using namespace std::chrono_literals;
  std::vector<std::string> argv{SelfPath().string()};
  if (common != nullptr) {
    argv.insert(argv.end(), {"--domain", std::to_string(common->domain), "--rig", common->rig, "--log-level",
                             common->log_level});
    if (!common->dds_config.empty()) argv.insert(argv.end(), {"--dds-config", common->dds_config});
  }
  argv.insert(argv.end(), args.begin(), args.end());
  // This build, not whatever the path holds now: a rebuild during a long
  // `reproduce` must not start the next step from another binary, or fail
  // to start it while the linker writes the file (seen: "cannot start
  // rockex: No such file or directory"). The services a step starts are
  // still found by path (ServiceBinary).
  util::Process p(argv, {}, stderr_path.string(), SelfExecutable().string());
  while (auto line = p.ReadLine(24h)) {
    std::printf("%s%s\n", prefix.c_str(), line->c_str());
    std::fflush(stdout);
  }
  const auto rc = p.Wait(60s);
  return rc ? *rc : -1;
}

}  // namespace rockex::cli
