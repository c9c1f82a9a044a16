#include "util/cli.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "util/quote.h"
#include "util/suggest.h"

namespace rockex::util {
namespace {
std::string EnvOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return (v != nullptr && *v != '\0') ? std::string(v) : fallback;
}

CLI::Validator NumberAbove(double floor, bool inclusive, const char* what) {
  return CLI::Validator(
      [floor, inclusive, what](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || (inclusive ? v < floor : v <= floor)) {
          return std::string("must be a number ") + what + ", not " + QuotePrefix(text);
        }
        return {};
      },
      inclusive ? "NONNEGATIVE" : "POSITIVE");
}
}  // namespace

namespace {
// The options AddCommonOptions filled, read back by Parse once parsed (they
// live in main for the whole process).
const CommonOptions* parsed_options = nullptr;
Invocation invocation;

// Records the invocation; `--security` becomes ROCKEX_SECURITY for the
// child processes (a rig stack's services), which pick their own identity.
// ROCKEX_IDENTITY is this process's only: it is read and removed.
void RecordInvocation(const CLI::App& app, int argc, char** argv) {
  invocation = {};
  std::string program = argc > 0 ? argv[0] : app.get_name();
  if (const auto slash = program.rfind('/'); slash != std::string::npos) program.erase(0, slash + 1);
  invocation.program = program;
  for (const CLI::App* sub : app.get_subcommands()) invocation.command = sub->get_name();
  if (parsed_options == nullptr) return;
  invocation.rig = parsed_options->rig;
  if (!parsed_options->security.empty()) {
    invocation.security_dir = std::filesystem::absolute(parsed_options->security).lexically_normal().string();
    ::setenv("ROCKEX_SECURITY", invocation.security_dir.c_str(), 1);
  } else {
    ::unsetenv("ROCKEX_SECURITY");  // `--security ''` turns it off for the children too
  }
  if (const char* id = std::getenv("ROCKEX_IDENTITY"); id != nullptr) {
    invocation.identity = id;
    ::unsetenv("ROCKEX_IDENTITY");
  }
}
}  // namespace

const Invocation& CurrentInvocation() { return invocation; }

CLI::Validator Positive() { return NumberAbove(0.0, false, "> 0"); }
CLI::Validator NonNegative() { return NumberAbove(0.0, true, ">= 0"); }

void AddCommonOptions(CLI::App& app, CommonOptions& options) {
  options.rig = EnvOr("ROCKEX_RIG", options.rig);
  options.log_level = EnvOr("ROCKEX_LOG_LEVEL", options.log_level);
  options.dds_config = EnvOr("CYCLONEDDS_URI", options.dds_config);
  options.security = EnvOr("ROCKEX_SECURITY", options.security);
  parsed_options = &options;
  const std::string domain = EnvOr("ROCKEX_DOMAIN", "");
  if (!domain.empty()) {
    char* end = nullptr;
    const long d = std::strtol(domain.c_str(), &end, 10);
    if (end != nullptr && *end == '\0' && d >= 0 && d <= 232) options.domain = static_cast<int>(d);
  }
  app.add_option("--domain", options.domain, "DDS domain id (env ROCKEX_DOMAIN)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--rig", options.rig, "rig id; its topics live in partition rig/<id> (env ROCKEX_RIG)")
      ->capture_default_str();
  app.add_option("--log-level", options.log_level, "trace|debug|info|warn|error|off (env ROCKEX_LOG_LEVEL)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  app.add_option("--dds-config", options.dds_config,
                 "Cyclone DDS configuration: file URI or inline XML (env CYCLONEDDS_URI)");
  app.add_option("--security", options.security,
                 "DDS Security: the PKI directory of `rockex security init`; this process takes its own "
                 "identity in it by program and --rig (env ROCKEX_SECURITY; off when empty)");
}

int ExitCodeFor(const std::exception& e) {
  return dynamic_cast<const UsageErrorTag*>(&e) != nullptr ? kUsageError : 1;
}

std::optional<std::string> UnknownSubcommand(const CLI::App& app, int argc, const char* const* argv) {
  const auto subcommands = app.get_subcommands([](const CLI::App*) { return true; });
  if (subcommands.empty()) return std::nullopt;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") return std::nullopt;
    if (word.size() > 1 && word[0] == '-') {
      if (word.find('=') != std::string::npos) continue;  // --rig=R
      const CLI::Option* opt = app.get_option_no_throw(word);
      if (opt != nullptr && opt->get_items_expected_max() > 0) ++i;  // its value
      continue;
    }
    for (const CLI::App* sub : subcommands) {
      if (sub->check_name(word)) return std::nullopt;
    }
    return word;
  }
  return std::nullopt;
}

std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (const auto word = UnknownSubcommand(app, argc, argv)) {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
        names.push_back(sub->get_name());
      }
      const auto nearest = NearestName(*word, names);
      std::cerr << app.get_name() << ": error: unknown command " << QuotePrefix(*word)
                << (nearest ? "; did you mean '" + *nearest + "'?" : std::string()) << " (see --help)\n";
      return kUsageError;
    }
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    std::cerr << app.get_name() << ": error: " << what << " (see --help)\n";
    return kUsageError;
  }
  RecordInvocation(app, argc, argv);
  return std::nullopt;
}

}  // namespace rockex::util
