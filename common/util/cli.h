// Command-line conventions shared by every rockex binary: --domain, --rig,
// --log-level, --dds-config, --security and --help, and one-line errors with
// exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <optional>
#include <string>

namespace rockex::util {

struct CommonOptions {
  int domain = 0;              // DDS domain id; env ROCKEX_DOMAIN
  std::string rig = "rig1";    // rig id; partition "rig/<rig>"; env ROCKEX_RIG
  std::string log_level = "info";  // trace|debug|info|warn|error|off; env ROCKEX_LOG_LEVEL
  std::string dds_config;      // Cyclone config (file URI or XML); env CYCLONEDDS_URI
  std::string security;        // DDS Security PKI directory (rockex security init); env ROCKEX_SECURITY
};

// How this process was started, for a choice made far from main: the DDS
// Security identity every dds::Participant of the process takes
// (security/identity.h) follows from the program, its subcommand and --rig.
// Filled by AddCommonOptions and Parse; `security_dir` empty: security off.
// `identity` is ROCKEX_IDENTITY when set (one process acting as another
// identity: tests, an operator's console as observer), else empty.
struct Invocation {
  std::string program;       // argv[0]'s basename
  std::string command;       // the parsed subcommand ("" for a service)
  std::string rig;
  std::string security_dir;  // absolute
  std::string identity;
};
const Invocation& CurrentInvocation();

// Adds the common flags to `app` (defaults from the environment).
void AddCommonOptions(CLI::App& app, CommonOptions& options);

// Parses; on --help prints help and returns 0, on a bad flag prints one line
// ("<app>: error: ...") to stderr and returns 2; returns nullopt to go on.
// When `app` has subcommands and the first word is none of them, the line
// is "<app>: error: unknown command 'trian'; did you mean 'train'? (see --help)"
// (the suggestion only when one is near: util::NearestName).
std::optional<int> Parse(CLI::App& app, int argc, char** argv);

// The first word of argv[1..argc) that is neither a flag of `app` nor the
// value of one (`--rig R`), when it names none of app's subcommands; nullopt
// when it does, when there is no such word, or when `app` has no subcommands.
// Scanning stops at "--".
std::optional<std::string> UnknownSubcommand(const CLI::App& app, int argc, const char* const* argv);

// Flag validators with a plain message ("must be a number > 0, not 0");
// CLI11's PositiveNumber / NonNegativeNumber name a range up to 1.8e308.
CLI::Validator Positive();
CLI::Validator NonNegative();

// Exit code for a usage/configuration error detected after parsing.
inline constexpr int kUsageError = 2;

// Mixed into exceptions that mean "the user's flags or configuration are
// wrong" (a malformed Cyclone config, say): binaries exit with kUsageError.
struct UsageErrorTag {
  virtual ~UsageErrorTag() = default;
};

// Exit code for an exception escaping a command: 2 for usage errors, else 1.
int ExitCodeFor(const std::exception& e);

}  // namespace rockex::util
