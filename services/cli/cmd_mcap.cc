// rockex-cli-requires: rockex_recording
// `rockex mcap info|validate|recover`: look into, check and repair MCAP
// recordings (common/recording).
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "recording/mcap_reader.h"
#include "recording/mcap_recover.h"
#include "recording/mcap_validate.h"
#include "recording/stamp_text.h"

namespace {

using namespace rockex::recording;

int Info(const std::string& path) {
  McapReader reader(path);
  const Statistics& s = reader.statistics();
  std::cout << "file:      " << path << "\n"
            << "library:   " << reader.header().library << "\n"
            << "profile:   " << reader.header().profile << "\n"
            << "indexed:   " << (reader.indexed() ? "yes" : "no (linear scan; run `rockex mcap recover`)") << "\n"
            << "messages:  " << s.message_count << "\n"
            << "chunks:    " << s.chunk_count << "\n";
  if (s.message_count > 0) {
    std::cout << "start:     " << s.message_start_time_ns << " ns (" << SecondsText(s.message_start_time_ns) << " s)\n"
              << "end:       " << s.message_end_time_ns << " ns (" << SecondsText(s.message_end_time_ns) << " s)\n"
              << "duration:  " << SecondsText(s.message_end_time_ns - s.message_start_time_ns) << " s\n";
  }
  std::cout << "schemas:   " << reader.schemas().size() << "\n";
  for (const auto& [id, schema] : reader.schemas()) {
    std::cout << "  [" << id << "] " << schema.name << " (" << schema.encoding << ", " << schema.data.size()
              << " bytes)\n";
  }
  std::cout << "channels:  " << reader.channels().size() << "\n";
  for (const auto& [id, c] : reader.channels()) {
    auto n = s.channel_message_counts.find(id);
    std::cout << "  [" << id << "] " << c.topic << "  " << (n == s.channel_message_counts.end() ? 0 : n->second)
              << " msgs  " << c.message_encoding;
    if (const Schema* schema = reader.SchemaOf(c)) std::cout << "  " << schema->name;
    for (const auto& [k, v] : c.metadata) std::cout << "  " << k << "=" << v;
    std::cout << "\n";
  }
  return 0;
}

int ValidateCmd(const std::string& path) {
  ValidationReport r = Validate(path);
  for (const auto& e : r.errors) std::cout << "error: " << e << "\n";
  std::cout << (r.ok() ? "OK" : "INVALID") << ": " << r.message_count << " messages, " << r.chunk_count
            << " chunks, " << r.channel_count << " channels, " << r.schema_count << " schemas, summary "
            << (r.has_summary ? "yes" : "no") << ", " << r.file_bytes << " bytes\n";
  return r.ok() ? 0 : 1;
}

int RecoverCmd(const std::string& in, const std::string& out) {
  RecoveryReport r = Recover(in, out);
  for (const auto& w : r.warnings) std::cout << "warning: " << w << "\n";
  std::cout << "recovered " << r.messages << " messages, " << r.channels << " channels, " << r.schemas
            << " schemas from " << r.used_bytes << " of " << r.input_bytes << " bytes ("
            << (r.input_complete ? "input was complete" : "input was cut short") << "; " << r.chunks_complete
            << " whole chunks, " << r.chunks_salvaged << " salvaged";
  if (r.orphan_messages > 0) std::cout << ", " << r.orphan_messages << " messages without a channel dropped";
  std::cout << ") -> " << out << "\n";
  ValidationReport v = Validate(out);
  if (!v.ok()) {
    std::cout << "error: recovered file does not validate: " << v.errors.front() << "\n";
    return 1;
  }
  return 0;
}

struct McapArgs {
  std::string file;
  std::string in;
  std::string out;
};

const rockex::cli::Registrar kMcap{
    "mcap", "inspect, validate and recover MCAP recordings",
    [](CLI::App& sub, const rockex::util::CommonOptions&) -> rockex::cli::RunFn {
      auto args = std::make_shared<McapArgs>();
      sub.require_subcommand(1);
      CLI::App* info = sub.add_subcommand("info", "print schemas, channels, message counts and time range");
      info->add_option("FILE", args->file, "MCAP file")->required();
      CLI::App* validate = sub.add_subcommand("validate", "check structure, CRCs and indexes; exit 0 when valid, 1 if not");
      validate->add_option("FILE", args->file, "MCAP file")->required();
      CLI::App* recover = sub.add_subcommand("recover", "rebuild a complete, indexed file from a cut or crashed one");
      recover->add_option("IN", args->in, "damaged MCAP file")->required();
      recover->add_option("OUT", args->out, "file to write")->required();
      return [=]() -> int {
        if (info->parsed()) return Info(args->file);
        if (validate->parsed()) return ValidateCmd(args->file);
        if (recover->parsed()) return RecoverCmd(args->in, args->out);
        return rockex::util::kUsageError;
      };
    }};

}  // namespace
